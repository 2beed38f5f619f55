"""Formatting shared by the README's figure blocks (scripts/lib/figure_blocks/)."""


def length(m):
    """A length in metres, as a person writes it."""
    if m < 0.01:
        return f"{m * 1000:.1f} mm"
    if m < 1.0:
        return f"{m * 100:.1f} cm"
    return f"{m:.2f} m"


def deg(d):
    return f"{d:.3f} deg" if d < 1 else f"{d:.2f} deg"


def seconds(s):
    return f"{s:.2f} s"


class Table:
    def __init__(self, figures):
        self.f = figures

    def get(self, key):
        if key not in self.f:
            raise KeyError(f"figure {key} is not in doc/figures.yaml: run scripts/benchmark")
        return self.f[key]

    def hi(self, key, fmt):
        """The largest value: the worst of an error, a cost, a time."""
        return fmt(self.get(key)[1])

    def lo(self, key, fmt):
        """The smallest value: the worst of a share kept."""
        return fmt(self.get(key)[0])

    def span(self, key, fmt):
        lo, hi = self.get(key)
        return f"{fmt(lo)}-{fmt(hi)}" if fmt(lo) != fmt(hi) else fmt(hi)
