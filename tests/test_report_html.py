"""The benchmark's report.html is well-formed, self-contained HTML on a real small run.

Oracle: the standard library's ``html.parser`` -- every tag closed in order, every ``<li>``
inside a list, table cells inside rows, no Markdown syntax (backticks, ``![``) left in the text,
every image an embedded PNG that decodes to the bytes written beside the report.
"""

import base64
from html.parser import HTMLParser
from pathlib import Path

import pytest
from typer.testing import CliRunner

from optitraj.bench.report import report_html
from optitraj.cli import app

ROOT = Path(__file__).parent.parent
VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "wbr"}
PARENT = {"li": {"ul", "ol"}, "tr": {"thead", "tbody", "table"}, "td": {"tr"}, "th": {"tr"},
          "thead": {"table"}, "tbody": {"table"}}


class Checker(HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack, self.errors, self.text, self.images, self.counts = [], [], [], [], {}

    def handle_starttag(self, tag, attrs):
        self.counts[tag] = self.counts.get(tag, 0) + 1
        if tag in PARENT and (not self.stack or self.stack[-1] not in PARENT[tag]):
            self.errors.append(f"<{tag}> inside <{self.stack[-1] if self.stack else None}>")
        if tag == "img":
            self.images.append(dict(attrs))
        if tag not in VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag, attrs):
        self.handle_starttag(tag, attrs)
        if tag not in VOID:
            self.stack.pop()

    def handle_endtag(self, tag):
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"</{tag}> closes <{self.stack[-1] if self.stack else None}>")
        else:
            self.stack.pop()

    def handle_data(self, data):
        if "style" not in self.stack:
            self.text.append(data)


def check(page: str) -> Checker:
    c = Checker()
    c.feed(page)
    c.close()
    assert page.lstrip().lower().startswith("<!doctype html>")
    assert not c.errors, c.errors[:5]
    assert not c.stack, f"unclosed: {c.stack}"
    text = "".join(c.text)
    assert "`" not in text and "![" not in text and "|---" not in text
    return c


@pytest.fixture(scope="module")
def bench_dir(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("bench")
    suite = tmp / "suite.yaml"
    suite.write_text("""name: tiny html
repeats: 1
families:
  - name: wp
    generator: waypoints
    joints: 2
    sizes: [3, 4]
    per_size: 1
    seed: 2
    methods: [min_time_rest_chain, ruckig_chain]
""")
    out = tmp / "bench"
    r = CliRunner().invoke(app, ["bench", str(suite), "-o", str(out)])
    assert r.exit_code == 0, r.output
    return out


def test_real_report_is_well_formed_and_self_contained(bench_dir):
    page = (bench_dir / "report.html").read_text(encoding="utf-8")
    c = check(page)
    md = (bench_dir / "report.md").read_text()
    assert c.counts.get("li", 0) == sum(line.startswith("- ") for line in md.splitlines())
    assert c.counts.get("table", 0) == md.count("\n|---") and c.counts["table"] >= 2
    assert c.counts.get("code", 0) >= 2  # the notes' `worst_ratio`, `duration_ratio`
    pngs = sorted(bench_dir.glob("*.png"))
    assert pngs and len(c.images) == len(pngs)
    written = {p.read_bytes() for p in pngs}
    for img in c.images:
        head, _, data = img["src"].partition(",")
        assert head == "data:image/png;base64" and base64.b64decode(data) in written
    assert "<title>optitraj benchmark: tiny html" in page


def test_markdown_constructs_and_raw_html_are_rendered_safely():
    md = ("# Run <1>\n\nNote `a_b` and <script>x</script> & 5 < 6.\n\n- one `x`\n- two\n\n"
          "![p.png](p.png)\n\n| m | v |\n|---|---|\n| `k` | 1 |\n\n![missing.png](missing.png)\n")
    page = report_html(md, {"p.png": b"\x89PNG fake"})
    c = check(page)
    assert "<script>" not in page and "&lt;script&gt;" in page
    assert c.counts["ul"] == 1 and c.counts["li"] == 2 and c.counts["code"] == 3
    assert c.images[0]["src"] == "data:image/png;base64," + base64.b64encode(b"\x89PNG fake").decode()
    assert c.images[1]["src"] == "missing.png"  # unknown names stay links, not empty data URIs
    assert "<title>Run &lt;1&gt;</title>" in page
