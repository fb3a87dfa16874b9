"""``python -m vbishm.verify``: the scrub's command (:mod:`vbishm.pipeline.scrub`)."""

from vbishm.pipeline.scrub import main

if __name__ == "__main__":
    raise SystemExit(main())
