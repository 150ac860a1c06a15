"""What the test folders and the benchmarks share.

Real servers (uvicorn, PostgreSQL, the simulated Pepper), the databases of each backend, the
API's token and settings, and the steps many tests take.

Importable as ``support`` with ``tests/`` on the path (pytest's ``pythonpath``; the benchmarks'
``PYTHONPATH=backend:benchmarks:tests``)."""
