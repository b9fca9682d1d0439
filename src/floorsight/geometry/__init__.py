"""Camera models, rigid transforms and the transform tree."""
