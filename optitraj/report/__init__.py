"""Writers (JSON, CSV, Markdown) and plots; matplotlib is imported only in ``plots``."""

from .writers import results_document, write_results

__all__ = ["results_document", "write_results"]
