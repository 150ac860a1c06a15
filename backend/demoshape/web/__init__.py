"""The HTTP API (FastAPI) over the study domain."""
