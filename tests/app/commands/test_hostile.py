"""Two hostile inputs of every family (tests/support/hostile_cases.py), each asserting its
one-line outcome, its time and its peak memory; ``python3 dev.py bench hostile`` runs all."""

from __future__ import annotations

import pytest
from support.hostile_cases import build_cases, run_case

pytestmark = pytest.mark.slow  # building the cases' files alone takes seconds

#: The promise: one clear line, under this time and memory (docs/limits.md).
SECONDS = 60.0
PEAK_MB = 4096.0

#: Two of every family, the cheaper ones (the sweep has the rest).
CHOSEN = {
    "model crash": ("IFC placement that refers to itself", "not a model at all, named .glb"),
    "expansion": ("glTF node tree 10 wide, 12 deep", "3MF with 500,000 build items"),
    "big JSON": ("validate 200,000 chains", "analyze a plan with a key twice"),
    "physics": ("particle mass 1e30 g", "pitch 1e-7 mm, 4,096 chains"),
    "limits": ("--max-mb inf", "a curve with one 300 KB line"),
    "files": ("a project naming /etc/passwd as its example", "a project naming ../ as its example"),
}


@pytest.fixture(scope="module")
def cases(tmp_path_factory):
    built = build_cases(tmp_path_factory.mktemp("hostile"))
    return {(c.family, c.name): c for c in built}


@pytest.mark.parametrize(
    ("family", "name"), [(family, name) for family, names in CHOSEN.items() for name in names]
)
def test_a_hostile_input_ends_in_its_promised_outcome(cases, family, name):
    case = cases[(family, name)]
    outcome = run_case(case, seconds=SECONDS * 2)
    assert outcome.meets(case), (outcome.kind, outcome.line)
    assert outcome.seconds < SECONDS
    assert outcome.peak_mb < PEAK_MB


def test_every_family_has_two_chosen_cases(cases):
    families = {family for family, _ in cases}
    assert families == set(CHOSEN)
    for family, names in CHOSEN.items():
        assert len(names) == 2 and all((family, n) in cases for n in names)
