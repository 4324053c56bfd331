"""The layers of docs/architecture.md hold: what may import what, no circle, nothing private across modules,
ROS only in nodes/, a small package root, modules of a readable size."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "tiltrotor_advisor"
# docs/architecture.md: each subpackage (or root module) on its floor; a module imports only from its own
# subpackage or from floors below.  Subpackages on one floor are independent of each other.
LAYERS = {
    "output": 0, "plotting": 0, "launch": 0, "security": 0,
    "model": 1,
    "takeoff": 2,
    "optimal": 3, "simulation": 3, "recording": 3,
    "analysis": 4, "advisory": 4,
    "campaign": 5,
    "cli": 6, "nodes": 6,
}
ROS = ("rclpy", "tiltrotor_msgs", "rcl_interfaces", "builtin_interfaces", "diagnostic_msgs", "geometry_msgs",
       "nav_msgs", "std_msgs", "lifecycle_msgs")  # ament_index_python (a file index) may be asked, as bag_writer does
ROOT_MODULES_AT_MOST = 5
LINES_AT_MOST = 400
LONGER_BY_CHOICE: dict = {  # one cohesive thing each (docs/architecture.md); none today
}


def modules() -> dict[str, Path]:
    """dotted name (without the package) -> file."""
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        found[name] = path
    return found


def imports(name: str, path: Path) -> list[tuple[str, list[str], int]]:
    """(imported module, names, line) of every import in the module, relative ones resolved, package-relative."""
    tree = ast.parse(path.read_text())
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
                names = [alias.name for alias in node.names]
                if node.module is None:  # from . import x: each x is a module
                    found += [(".".join(base + [n]), [], node.lineno) for n in names]
                    continue
                found.append((target, names, node.lineno))
            else:
                found.append(("@" + node.module, [a.name for a in node.names], node.lineno))
        elif isinstance(node, ast.Import):
            found += [("@" + alias.name, [], node.lineno) for alias in node.names]
    result = []
    for target, names, line in found:
        if target.startswith("@tiltrotor_advisor"):
            target = target[len("@tiltrotor_advisor."):] if target != "@tiltrotor_advisor" else ""
        result.append((target, names, line))
    return result


MODULES = modules()


def floor(name: str) -> tuple[str, int]:
    top = name.split(".")[0]
    return top, LAYERS[top]


def test_every_subpackage_and_root_module_has_a_floor():
    tops = {name.split(".")[0] for name in MODULES if name}
    assert tops <= set(LAYERS), tops - set(LAYERS)


def test_no_upward_or_sideways_import():
    wrong = []
    for name, path in MODULES.items():
        if not name:
            continue
        top, level = floor(name)
        for target, _, line in imports(name, path):
            if target.startswith("@") or not target:
                continue
            other, other_level = floor(target)
            if other != top and other_level >= level:
                wrong.append(f"{name}:{line} imports {target} (floor {other_level} from floor {level})")
    assert not wrong, "\n".join(wrong)


def test_no_import_circle():
    graph = {name: set() for name in MODULES}
    for name, path in MODULES.items():
        for target, _, _ in imports(name, path):
            if not target.startswith("@"):
                graph[name].add(target if target in MODULES else target.rsplit(".", 1)[0])
    state, stack, circles = {}, [], []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if nxt not in graph or nxt == node or nxt == "":
                continue
            if state.get(nxt) == "open":
                circles.append(stack[stack.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node)
    assert not circles, "\n".join(" -> ".join(c) for c in circles)


def test_nothing_private_is_imported_across_modules():
    wrong = [f"{name}:{line} imports {n} from {target}" for name, path in MODULES.items()
             for target, names, line in imports(name, path) if not target.startswith("@") and target != name
             for n in names if n.startswith("_")]
    assert not wrong, "\n".join(wrong)


def test_ros_only_in_the_nodes():
    wrong = [f"{name}:{line} imports {target[1:]}" for name, path in MODULES.items()
             if not name.startswith("nodes") for target, _, line in imports(name, path)
             if target.startswith("@") and target[1:].split(".")[0] in ROS]
    assert not wrong, "\n".join(wrong)


def test_the_package_root_is_small():
    root = [p.name for p in PACKAGE.glob("*.py") if p.name != "__init__.py"]
    assert len(root) <= ROOT_MODULES_AT_MOST, root


@pytest.mark.parametrize("name", sorted(n for n in MODULES if n))
def test_modules_are_of_a_readable_size(name):
    path = MODULES[name]
    relative = str(path.relative_to(PACKAGE))
    lines = len(path.read_text().splitlines())
    if relative in LONGER_BY_CHOICE:
        assert lines <= 2 * LINES_AT_MOST, relative
    else:
        assert lines <= LINES_AT_MOST, f"{relative}: {lines} lines"


def test_the_architecture_document_shows_these_floors():
    text = (PACKAGE.parent / "docs" / "architecture.md").read_text()
    for top, level in LAYERS.items():
        assert f"`{top}" in text, top
    for relative in LONGER_BY_CHOICE:
        assert relative in text, relative


def subpackage_imports() -> dict[tuple[str, str], int]:
    """(importer, imported) subpackage -> number of import statements between them."""
    counts: dict = {}
    for name, path in MODULES.items():
        if not name:
            continue
        top = name.split(".")[0]
        for target, _, _ in imports(name, path):
            if target.startswith("@") or not target:
                continue
            other = target.split(".")[0]
            if other != top:
                counts[(top, other)] = counts.get((top, other), 0) + 1
    return counts


def diagram() -> str:
    """The floors, top down, each subpackage with what it imports: docs/architecture.md shows it."""
    counts = subpackage_imports()
    lines = []
    for level in sorted(set(LAYERS.values()), reverse=True):
        for top in sorted(t for t, floor_ in LAYERS.items() if floor_ == level):
            uses = sorted((other for (importer, other) in counts if importer == top),
                          key=lambda other: (-LAYERS[other], other))
            lines.append(f"    floor {level}  {top:<11} imports {', '.join(uses) or 'nothing of the package'}")
    return "\n".join(lines)


def test_the_architecture_document_shows_the_diagram_of_this_code():
    text = (PACKAGE.parent / "docs" / "architecture.md").read_text()
    assert diagram() in text, "docs/architecture.md is out of date: python test/test_architecture.py prints it"


if __name__ == "__main__":
    print(diagram())


EQUATIONS = {  # docs/architecture.md's table: each equation stands in a comment of the module named there
    "model/dynamics.py": ["(1)", "(2)", "(4)", "(5)", "(6)", "(7)", "(9)", "(10)"],
    "model/rotor.py": ["(12)", "(13)", "(14)", "(16)", "(17)", "(18)", "(19)", "(20)", "(21)", "(22)"],
    "model/aerodynamics.py": ["(A1)", "(A2)", "(A3)", "(A12)", "(A21)", "(A22)"],
    "takeoff/pilot_delay.py": ["(48)"],
    "optimal/optimizer.py": ["(31)", "(32)", "(33)"],
    "optimal/problems.py": [f"({n})" for n in range(34, 48)],
}


@pytest.mark.parametrize("relative", sorted(EQUATIONS))
def test_each_equation_is_one_hop_from_its_number(relative):
    text = (PACKAGE / relative).read_text()
    missing = [number for number in EQUATIONS[relative] if number not in text]
    assert not missing, f"{relative} does not name {missing}"
    assert relative in (PACKAGE.parent / "docs" / "architecture.md").read_text()
