"""The HTML report (Jinja2 template, matplotlib figures embedded)."""
