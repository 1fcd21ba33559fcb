"""Snakemake entry points: thin glue between the workflow and the library (no physics here)."""
