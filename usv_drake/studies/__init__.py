"""Many runs side by side: laws and escapes, vessel models, benchmarks, sweeps."""
