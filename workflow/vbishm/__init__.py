"""vbishm: parameter studies of bridge damage detection from vehicle-induced vibration.

Layers, each a module or package with one job, no arrow back:
config -> passage (bridge, vehicle, roughness, interaction, sampling) -> features
-> detection -> plots; :mod:`vbishm.io` holds every file schema, :mod:`vbishm.states`
the damage states by name, :mod:`vbishm.guards` and :mod:`vbishm.jobs` the workflow's
support.
"""
