"""``python -m vbishm.design``: the sensor-layout design's command (:mod:`vbishm.study.design`)."""

from vbishm.study.design import main

if __name__ == "__main__":
    raise SystemExit(main())
