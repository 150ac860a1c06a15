"""The use cases over the store, one module each, with the caches and transactions they share."""
