"""Tests of exoopt.anthropometry against de Leva (1996) and seed 003 (Firmani & Park 2009)."""

import dataclasses

import pytest

from exoopt.anthropometry import REFERENCE_HEIGHT, Segment, Subject, de_leva_table

LIMBS = ("upper_arm", "forearm", "hand", "thigh", "shank", "foot")


@pytest.mark.parametrize(
    ("segment", "length", "mass", "com", "inertia"),
    [
        # Seed 003 Table 2 (female-based de Leva set, 63 kg), with the table's own lengths.
        ("thigh", 0.3616, 9.311, 0.1304, 0.1658),
        ("shank", 0.4337, 3.030, 0.1915, 0.0419),
    ],
)
def test_reproduces_seed_003_table_2(segment, length, mass, com, inertia):
    subject = Subject(height=1.70, mass=63.0, sex="female", lengths={segment: length})
    result = subject.segment(segment)
    # 1 %: Table 2 prints 4 significant figures, and its COM values differ from de Leva's
    # fraction x length by up to 0.2 % (thigh 0.3612 x 0.3616 m = 0.1306 m vs 0.1304 m).
    assert result.length == length
    assert result.mass == pytest.approx(mass, rel=0.01)
    assert result.com == pytest.approx(com, rel=0.01)
    assert result.inertia == pytest.approx(inertia, rel=0.01)


@pytest.mark.parametrize(("sex", "expected"), [("male", 1.0), ("female", 0.9999)])
def test_mass_fractions_sum_to_one(sex, expected):
    table = de_leva_table(sex)
    total = table["head"].mass_fraction + table["trunk"].mass_fraction
    total += 2.0 * sum(table[name].mass_fraction for name in LIMBS)
    # 2e-4: the fractions are printed to 4 decimals; the README states 1.000 and 0.9999.
    assert total == pytest.approx(expected, abs=2e-4)


def test_parallel_axis_matches_two_point_masses():
    # Two point masses, 2 kg at 0.1 m and 3 kg at 0.6 m from the proximal joint. By hand:
    # COM = (2 x 0.1 + 3 x 0.6) / 5 = 0.4 m;
    # I about the COM = 2 x 0.3^2 + 3 x 0.2^2 = 0.18 + 0.12 = 0.30 kg m^2.
    link = Segment("link", length=1.0, mass=2.0, com=0.1, inertia=0.0)
    combined = link.with_added_mass(3.0, position=0.6)
    assert combined.mass == pytest.approx(5.0, rel=1e-12)  # float rounding only
    assert combined.com == pytest.approx(0.4, rel=1e-12)
    assert combined.inertia == pytest.approx(0.30, rel=1e-12)
    assert combined.length == link.length


def test_added_mass_own_inertia_adds_directly():
    # An attachment at the segment's own COM shifts nothing: inertias simply add.
    shank = Segment("shank", length=0.43, mass=3.0, com=0.19, inertia=0.04)
    combined = shank.with_added_mass(1.0, position=0.19, inertia=0.01)
    assert combined.com == pytest.approx(0.19, rel=1e-12)  # float rounding only
    assert combined.inertia == pytest.approx(0.05, rel=1e-12)


def test_added_mass_rejects_negative_mass():
    link = Segment("link", length=1.0, mass=2.0, com=0.5, inertia=0.1)
    with pytest.raises(ValueError, match="mass"):
        link.with_added_mass(-1.0, position=0.5)
    with pytest.raises(ValueError, match="inertia"):
        link.with_added_mass(1.0, position=0.5, inertia=-0.1)


def test_stature_scaling():
    short = Subject(height=1.0, mass=70.0, sex="male")
    tall = Subject(height=2.0, mass=70.0, sex="male")
    for name, segment in short.segments.items():
        scaled = tall.segment(name)
        # Exact scaling up to float rounding: lengths and COMs x 2, inertia x 4 at equal mass.
        assert scaled.length == pytest.approx(2.0 * segment.length, rel=1e-12)
        assert scaled.com == pytest.approx(2.0 * segment.com, rel=1e-12)
        assert scaled.mass == pytest.approx(segment.mass, rel=1e-12)
        assert scaled.inertia == pytest.approx(4.0 * segment.inertia, rel=1e-12)


def test_reference_subject_gets_mean_lengths():
    subject = Subject(height=REFERENCE_HEIGHT["female"], mass=61.9, sex="female")
    assert subject.segment("thigh").length == pytest.approx(0.3685, rel=1e-12)


def test_segments_covers_the_table():
    assert set(Subject(1.8, 78.0, "male").segments) == set(de_leva_table("male"))


def test_hat_combines_head_arms_trunk():
    subject = Subject(height=1.741, mass=73.0, sex="male")
    s = subject.segments
    hat = subject.hat()
    l_trunk = s["trunk"].length
    # First moment about the hip, written out part by part (both arms hang from C7 height).
    parts = [
        (s["trunk"].mass, l_trunk - s["trunk"].com),
        (s["head"].mass, l_trunk + s["head"].length - s["head"].com),
        (2 * s["upper_arm"].mass, l_trunk - s["upper_arm"].com),
        (2 * s["forearm"].mass, l_trunk - s["upper_arm"].length - s["forearm"].com),
        (
            2 * s["hand"].mass,
            l_trunk - s["upper_arm"].length - s["forearm"].length - s["hand"].com,
        ),
    ]
    mass = sum(m for m, _ in parts)
    com = sum(m * y for m, y in parts) / mass
    inertia = sum(m * (y - com) ** 2 for m, y in parts) + s["trunk"].inertia
    inertia += s["head"].inertia + 2 * sum(s[n].inertia for n in ("upper_arm", "forearm", "hand"))
    assert hat.length == l_trunk
    # Float rounding only (sums of a few terms).
    assert hat.mass == pytest.approx(mass, rel=1e-12)
    assert hat.com == pytest.approx(com, rel=1e-12)
    assert hat.inertia == pytest.approx(inertia, rel=1e-12)
    # The body minus both legs: 1 - 2 x (0.1416 + 0.0433 + 0.0137) of 73 kg.
    assert hat.mass == pytest.approx(0.6028 * 73.0, rel=1e-12)
    # The hanging arms pull the COM below the trunk's own COM, the head pulls it up;
    # together it stays between hip and C7.
    assert 0.0 < hat.com < l_trunk


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"height": 0.3}, "height"),
        ({"height": 2.6}, "height"),
        ({"height": float("nan")}, "height"),
        ({"mass": 0.0}, "mass"),
        ({"mass": -70.0}, "mass"),
        ({"sex": "m"}, "sex"),
        ({"lengths": {"thigh": -0.4}}, "lengths"),
        ({"lengths": {"tibia": 0.4}}, "lengths"),
    ],
)
def test_subject_rejects_bad_input(kwargs, field):
    base = {"height": 1.8, "mass": 78.0, "sex": "male"}
    with pytest.raises(ValueError, match=field):
        Subject(**(base | kwargs))


def test_unknown_segment_is_named():
    with pytest.raises(ValueError, match="tibia"):
        Subject(1.8, 78.0, "male").segment("tibia")


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [({"length": 0.0}, "length"), ({"mass": -1.0}, "mass"), ({"inertia": -0.1}, "inertia")],
)
def test_segment_rejects_bad_input(kwargs, field):
    base = {"name": "link", "length": 0.4, "mass": 1.0, "com": 0.2, "inertia": 0.01}
    with pytest.raises(ValueError, match=field):
        Segment(**(base | kwargs))


def test_subject_is_frozen():
    subject = Subject(1.8, 78.0, "male", lengths={"thigh": 0.45})
    with pytest.raises(dataclasses.FrozenInstanceError):
        subject.mass = 80.0
    with pytest.raises(TypeError):
        subject.lengths["thigh"] = 0.5
