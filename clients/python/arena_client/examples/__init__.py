"""Example controllers built on arena_client (run with ``python -m arena_client.examples.wander``)."""
