"""Write ``validation.csv`` (the in-training evaluation, out of TensorBoard's events) for
runs made before training wrote it itself:

    python -m motionlab.curves RUN_DIR [RUN_DIR ...]
"""

from __future__ import annotations

import sys
from pathlib import Path

from motionlab.training.curves import write_curves


def main(argv: list[str] | None = None) -> None:
    folders = [Path(a) for a in (sys.argv[1:] if argv is None else argv)]
    if not folders:
        raise SystemExit("usage: python -m motionlab.curves RUN_DIR [RUN_DIR ...]")
    for folder in folders:
        written = write_curves(folder)
        print(f"wrote {written}" if written else f"{folder}: no in-training evaluation logged")


if __name__ == "__main__":
    main()
