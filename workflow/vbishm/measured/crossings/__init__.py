"""Vehicle crossings in a continuous record: the events, and each crossing's speed and axles.

- :mod:`.events`: the events of a record, and each one's speed, entry time and axles;
- :mod:`.axle_classes`: the fleet's classes, and which of them a crossing's gauges saw.
"""
