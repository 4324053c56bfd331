"""The README's message definitions are the .msg files' (so the documentation cannot drift from them)."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_readme_lists_every_field_of_every_message():
    readme = ROOT.joinpath("README.md").read_text()
    for path in sorted(ROOT.glob("msg_defs/tiltrotor_msgs/msg/*.msg")):
        fields = [line.split("#")[0].strip() for line in path.read_text().splitlines()]
        listing = "\n".join(f"        {f}" for f in fields if f)
        assert f"    tiltrotor_msgs/{path.stem}:\n{listing}\n" in readme, path.name
