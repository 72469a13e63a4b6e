"""Hypothesis strategies for designs in (and around) the paper's ranges."""

from hypothesis import strategies as st

# a link shorter than 1e-9 is 0: Segment refuses nonzero lengths below 1e-12 x
# the largest (its range policy), and the map keeps hypothesis's draws as they were
h_link = st.floats(0.0, 2.0, allow_nan=False).map(lambda x: 0.0 if x < 1e-9 else x)
half_width = st.floats(0.01, 4.5, allow_nan=False)
angle = st.floats(-3.1, 3.1, allow_nan=False)


@st.composite
def designs(draw: st.DrawFn) -> tuple[float, float, float, float, float]:
    return (draw(h_link), draw(h_link), draw(h_link), draw(half_width), draw(half_width))
