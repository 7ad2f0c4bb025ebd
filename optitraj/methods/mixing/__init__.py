"""Paper 000 section 5: position-velocity / position-acceleration / PVA mixing control."""
