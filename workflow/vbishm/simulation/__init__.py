"""The simulation: the bridge, vehicles, fleet, road, weather, their interaction, a passage.

And what turns a config into them (:mod:`.from_config`).
"""
