"""Pure image operations: colour, crops, morphology, edges, blobs, threshold tuning."""
