"""The integer id of each mechanism's kernels in :mod:`samm.mechanisms._dispatch`."""

RPR3 = 0
SERIAL2R = 1
FIVEBAR = 2
