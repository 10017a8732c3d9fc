"""``figures/REPORT.md``: the template that orders it, the claims table that opens it and the
Markdown-table helper that writes every table in it."""
