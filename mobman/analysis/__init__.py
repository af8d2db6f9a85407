"""What a result means: limits, ground contact (tip-over, friction) and verdicts."""
