"""Figures of a study, drawn from its files alone (no refitting).

One module per kind of study output: :mod:`.detection` (a plain study's detection file),
:mod:`.detectability` (a grid's map), :mod:`.simulation` (a passage pair, the order
selection), :mod:`.monitoring` (the control chart), over :mod:`.style`, which they share.
Which figure a study draws, with its caption and title, is :mod:`vbishm.outputs.figures`'
table. This ``__init__`` imports nothing, so that a job's code digest covers only the
modules it uses.
"""
