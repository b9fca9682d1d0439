"""Metrics against ground truth: detection P/R/F1, localisation error, the IPA map grid."""
