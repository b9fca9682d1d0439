"""Pictures: annotated images and plots."""
