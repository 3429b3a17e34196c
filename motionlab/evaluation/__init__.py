"""The official evaluation protocol: angle conversions, test windows and errors."""
