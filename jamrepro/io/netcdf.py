"""netCDF writing (atomic) and reading through xarray."""
from __future__ import annotations

import os
from pathlib import Path

import xarray as xr

from .atomic import atomic_path


def write_atomic(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Write ``ds`` to a temporary file beside ``path``, then rename it into place.

    An interrupted run leaves either the old file or none, never a truncated one.

    Args:
        ds: the dataset; numeric data variables of more than 1024 values are zlib-compressed
            (level 4).
        path: the target netCDF4 file.
    Returns: ``Path(path)``.
    """
    encoding = {v: {"zlib": True, "complevel": 4} for v in ds.data_vars
                if ds[v].dtype.kind in "fiu" and ds[v].size > 1024}
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding)
    return Path(path)


def open_dataset(path: str | os.PathLike) -> xr.Dataset:
    """Load a jamrepro dataset fully into memory (the file is closed on return).

    Args:
        path: a netCDF4 file.
    Returns: the loaded dataset.
    """
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return ds.load()
