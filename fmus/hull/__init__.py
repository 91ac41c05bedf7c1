"""The rigid hull: a cylinder pinned at its bottom end to the tendon top (paper section 4.1)."""
