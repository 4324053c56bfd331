"""Issue 24 item 6: the tables of docs/ that come from measured JSON are what `make docs` writes from the JSON
committed in bench/ (bench/doc_tables.py); a regenerated JSON with an old table, or a table edited by hand,
fails here."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("doc_tables", ROOT / "bench" / "doc_tables.py")
doc_tables = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(doc_tables)


@pytest.mark.parametrize("name", sorted(doc_tables.BLOCKS))
def test_a_generated_block_is_what_its_json_gives(name):
    shown = doc_tables.present(name)
    assert shown is not None, f"{doc_tables.BLOCKS[name][0]} lost its block `{name}`"
    assert shown == doc_tables.rendered(name), f"{doc_tables.BLOCKS[name][0]}: block `{name}` is stale: make docs"


def test_the_check_names_a_stale_block(tmp_path, monkeypatch, capsys):
    """A changed JSON makes `--check` fail naming the block; the document is not touched by the check."""
    for name in {source for _, sources, _ in doc_tables.BLOCKS.values() for source in sources} | \
            {document for document, _, _ in doc_tables.BLOCKS.values()}:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text((ROOT / name).read_text())
    bench, docs = tmp_path / "bench", tmp_path / "docs"
    document = (docs / "results.md").read_text()
    monkeypatch.setattr(doc_tables, "ROOT", tmp_path)
    assert doc_tables.main(["--check"]) == 0
    sweep = json.loads((bench / "envelope_verification.json").read_text())
    sweep["summary"]["problems"]["rto"]["counts"]["unverified"] = 3
    sweep["summary"]["target_met"] = False
    (bench / "envelope_verification.json").write_text(json.dumps(sweep))
    assert doc_tables.main(["--check"]) == 1
    assert "block `envelope-verification` differs" in capsys.readouterr().out
    assert (docs / "results.md").read_text() == document
    assert doc_tables.main([]) == 0  # make docs
    rewritten = (docs / "results.md").read_text()
    rto_row = next(line for line in doc_tables.present("envelope-verification").splitlines() if line.startswith("| RTO"))
    assert rto_row.split(" | ")[2] == "3"  # problem, verified, unverified
    assert "**NOT met**" in doc_tables.present("envelope-verification")
    assert rewritten.count("<!-- generated: ") == document.count("<!-- generated: ")
    assert doc_tables.main(["--check"]) == 0
