"""What the study server's proxy and the 3D page's process agree on: a header and a path.

Kept apart from :mod:`.gate` and :mod:`.live` so that the proxy (``demoshape.web.viz_proxy``)
names them without importing viser, which only the page's process loads.
"""

SECRET_HEADER = "X-Demoshape-Viz-Secret"
"""The header that carries the per-start secret from the proxy to the page's process."""
FOLLOW_PATH = "/demoshape-follow"
"""Answered 204 after following the ``participant`` of its query (404: no such participant)."""
FOLLOW_PARAM = "participant"
"""The query parameter, of the page's address or :data:`FOLLOW_PATH`, naming a participant."""
