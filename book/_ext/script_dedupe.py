# Sphinx extension: drop script tags that appear twice on a page.
"""Remove duplicate ``<script>`` entries from each page.

sphinx-thebe (loaded by Jupyter Book) registers its inline configuration script once per
read phase, so a page can carry ``const THEBE_JS_URL = ...`` twice, which the browser reports
as a redeclaration error. Keeping the first copy of each identical script fixes that.
"""


def _dedupe(app, pagename, templatename, context, doctree):
    scripts = context.get("script_files")
    if not scripts:
        return
    seen, unique = set(), []
    for js in scripts:
        # the same script may be registered twice, with different priorities and with filename None
        # or "": compare the content only
        key = (str(getattr(js, "filename", js) or ""), tuple(sorted(getattr(js, "attributes", {}).items())))
        if key not in seen:
            seen.add(key)
            unique.append(js)
    context["script_files"] = unique


def setup(app):
    app.connect("html-page-context", _dedupe, priority=900)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
