"""Teaching by demonstration in simulation: drive an arm along Cartesian paths, record it,
and turn the recording into demonstrations in the target's frame (paper, Fig. 23)."""
