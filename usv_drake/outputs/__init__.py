"""Results on disk: the one atomic writer and output folder, CSV/JSON, graphs, figures."""
