"""Results on disk: time series, summaries, figures, the CLI's scenario options."""
