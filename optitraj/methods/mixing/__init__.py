"""Paper 000 section 5: position-velocity / position-acceleration / PVA mixing control."""

#: other method families this one builds on (checked by tests/test_architecture.py). Why:
#: mixing control runs on paper 000's minimum-time reference motion and re-plans it with the
#: same case fields, so it imports min_time's planners and case pieces, never the reverse.
USES = ("min_time",)
