"""Pre-registered fit windows (issue 13): a window may change only together with its written reason.

``tests/data/windows.json`` keeps, per config and window, the history of (values, reason); the
last entry must be what the config says, and no two entries with different values may share a
reason.  To change a window: edit the config (values and reason), then run
``python tests/test_windows.py register`` (it refuses a new value under an old reason).
"""
import json
import sys
from pathlib import Path

import pytest
import yaml

from jamrepro.pipeline.plan import fit_windows

ROOT = Path(__file__).resolve().parents[1]
REGISTRY = ROOT / "tests" / "data" / "windows.json"
SCALES = ("quick", "paper")


def _current(scale):
    return fit_windows(yaml.safe_load((ROOT / "config" / f"{scale}.yaml").read_text()))


def _history_ok(history):
    reasons = {}
    for entry in history:
        seen = reasons.setdefault(entry["reason"], entry["values"])
        if seen != entry["values"]:
            return False
    return True


@pytest.mark.parametrize("scale", SCALES)
def test_windows_are_registered_with_their_reasons(scale):
    registry = json.loads(REGISTRY.read_text())[scale]
    now = _current(scale)
    assert set(now) == set(registry), "windows added or removed: run `python tests/test_windows.py register`"
    for path, window in now.items():
        history = registry[path]
        assert history[-1] == window, (f"{scale}: window {path} is {window}, registered {history[-1]}: change "
                                       "its reason with it and register it")
        assert _history_ok(history), f"{scale}: window {path} changed under an unchanged reason"


def test_a_window_changed_without_its_reason_is_caught():
    history = [{"values": {"max_dphi": 0.1}, "reason": "the ladder's end"},
               {"values": {"max_dphi": 0.01}, "reason": "the ladder's end"}]
    assert not _history_ok(history)
    history[1]["reason"] = "above 1e-2 P(Delta phi) curves"
    assert _history_ok(history)


def register():
    registry = json.loads(REGISTRY.read_text()) if REGISTRY.exists() else {}
    for scale in SCALES:
        reg = registry.setdefault(scale, {})
        now = _current(scale)
        for path in list(reg):
            if path not in now:
                del reg[path]
        for path, window in now.items():
            history = reg.setdefault(path, [])
            if not history or history[-1] != window:
                history.append(window)
                if not _history_ok(history):
                    sys.exit(f"{scale}: {path} changes its values under a reason it had before; write a new reason")
    REGISTRY.write_text(json.dumps(registry, indent=1, sort_keys=True) + "\n")
    print(f"registered {REGISTRY}")


if __name__ == "__main__" and sys.argv[1:] == ["register"]:
    register()
