"""Hypothesis strategies for designs in (and around) the paper's ranges."""

from hypothesis import strategies as st

h_link = st.floats(0.0, 2.0, allow_nan=False)
half_width = st.floats(0.01, 4.5, allow_nan=False)
angle = st.floats(-3.1, 3.1, allow_nan=False)


@st.composite
def designs(draw: st.DrawFn) -> tuple[float, float, float, float, float]:
    return (draw(h_link), draw(h_link), draw(h_link), draw(half_width), draw(half_width))
