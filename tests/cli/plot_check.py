"""tests/cli/plot_check.py PNG REPORT W H [CHECK ...]: checks one of tools/plot-bench's images against the report it
was drawn from, by its pixels (Pillow and numpy, through image_check.py); exit status 1 and one line per failed
check. Always: PNG is a W x H PNG, not blank, with a plot area framed by dark lines (matplotlib's spines) whose
x axis spans the report's session time (the frames' and updates' times; an "image_error" run's too where the
image is the error plot: pass --error). The checks (C: a colour as #rrggbb, see matches()):

  shading        each update's interval shaded (in at least 90% of its columns, half the column or more of
                 plot-bench's SHADE), no column outside the intervals (3 px clear of them) shaded, and with no
                 update no SHADE anywhere
  line=C         at least 20 pixels of C inside the plot area
  legend=C       at least 10 pixels of C right of the plot area (the legend's sample of that series)
  absent=C       no pixel of C anywhere
  within=C       C inside the plot area only over the updates' intervals (3 px slack)
  solid=C:T0:T1[:H0:H1]
                 C in every column of the plot area over session time T0..T1 (only its rows from H0 to H1 of
                 its height, from the bottom, where given)
  dashed=C:T0:T1[:H0:H1]
                 C in 30-90% of those columns, missing from at least 8 separate runs of them: the dashes' gaps
  vline=C:T      a vertical line of C at time T: its column within 2 px, over 70% of the plot area's height
  note=C         at least 20 pixels of C (a note's text) in the middle of the plot area
"""
import json
import sys

import numpy as np

from image_check import read_rgb

SHADE = "#d6e4f7"  # tools/plot-bench's SHADE


def rgb(hexcolour):
    return np.array([int(hexcolour[k:k + 2], 16) for k in (1, 3, 5)])


def matches(img, colour, tol=12):
    """Pixels of colour: itself, or (lines are antialiased) mostly it over the white or shaded background, within
    tol per channel of such a blend of at least half colour."""
    p, c = img.astype(float), rgb(colour).astype(float)
    hit = np.zeros(img.shape[:2], bool)
    for back in (rgb("#ffffff"), rgb(SHADE)):
        d = c - back
        if not d.any():
            continue
        a = np.clip(((p - back) @ d) / (d @ d), 0.0, 1.0)  # how much of colour over back
        near = np.abs(p - (back + a[..., None] * d)).max(axis=2) <= tol
        hit |= near & (a >= 0.5)
    return hit | (np.abs(p - c).max(axis=2) <= tol)


def exactly(img, colour, tol=3):  # for the opaque shading
    return (np.abs(img.astype(int) - rgb(colour)) <= tol).all(axis=2)


def longest_run(mask):
    """Per row of a 2-D boolean array, the length of its longest run of True."""
    best = np.zeros(mask.shape[0], int)
    run = np.zeros(mask.shape[0], int)
    for col in mask.T:
        run = np.where(col, run + 1, 0)
        best = np.maximum(best, run)
    return best


def plot_area(img):
    """(left, top, right, bottom): the spines' columns and rows, the longest dark lines across the image."""
    dark = img.max(axis=2) < 100
    h, w = dark.shape
    rows = np.flatnonzero(longest_run(dark) >= 0.25 * w)
    cols = np.flatnonzero(longest_run(dark.T) >= 0.25 * h)
    assert len(rows) >= 2 and len(cols) >= 2, "no framed plot area (dark rows %s, columns %s)" % (rows, cols)
    return cols[0], rows[0], cols[-1], rows[-1]


def session_range(rep, error):
    ts = [f["t"] for f in rep["frames"]] + [v for u in rep.get("updates") or [] for v in (u["start"], u["end"])]
    if error and rep.get("image_error"):
        ts += [p["t"] for run in rep["image_error"]["runs"] for p in run["points"]]
    return min(ts), max(ts)


def main(argv):
    error = "--error" in argv
    argv = [a for a in argv if a != "--error"]
    path, report, want = argv[0], argv[1], (int(argv[2]), int(argv[3]))
    img = read_rgb(path)
    assert (img.shape[1], img.shape[0]) == want, "%s is %dx%d, expected %dx%d" % ((path, img.shape[1], img.shape[0])
                                                                                  + want)
    assert len(np.unique(img[::7, ::7].reshape(-1, 3), axis=0)) > 3, "%s is blank" % path
    rep = json.load(open(report))
    left, top, right, bottom = plot_area(img)
    t0, t1 = session_range(rep, error)
    col = lambda t: left + (t - t0) / (t1 - t0) * (right - left)
    inner = img[top + 2:bottom - 1, left + 2:right - 1]  # inside the spines; inner column c is image column c + left + 2
    cols = lambda a, b: slice(max(0, int(round(col(a))) - left - 2), max(0, int(round(col(b))) - left - 1))
    updates = [(u["start"], u["end"]) for u in rep.get("updates") or []]
    failed = []

    def check(ok, what):
        if not ok:
            failed.append("%s: %s" % (path, what))

    for arg in argv[4:]:
        name, _, value = arg.partition("=")
        parts = value.split(":")
        colour = parts[0]
        if name == "shading":
            shaded = exactly(inner, SHADE).mean(axis=0) >= 0.5  # per column of the plot area
            inside = np.zeros(len(shaded), bool)
            for a, b in updates:
                span = shaded[cols(a, b)]
                check(span.size and span.mean() >= 0.9, "the update over t = %g..%g is shaded in %.0f%% of its columns"
                      % (a, b, 100 * span.mean() if span.size else 0))
                lo, hi = cols(a, b).start - 3, cols(a, b).stop + 3
                inside[max(0, lo):max(0, hi)] = True
            check(not shaded[~inside].any(), "%d columns outside the updates are shaded: %s"
                  % (shaded[~inside].sum(), np.flatnonzero(shaded & ~inside)[:10] + left + 2))
            if not updates:
                check(not exactly(img, SHADE).any(), "SHADE in an image of a report without updates")
        elif name == "line":
            n = matches(inner, colour).sum()
            check(n >= 20, "%d pixels of %s in the plot area, expected a line of it" % (n, colour))
        elif name == "legend":
            n = matches(img[:, right + 2:], colour).sum()
            check(n >= 10, "%d pixels of %s right of the plot area, expected its legend entry" % (n, colour))
        elif name == "absent":
            n = matches(img, colour).sum()
            check(n == 0, "%d pixels of %s, expected none" % (n, colour))
        elif name == "within":
            present = matches(inner, colour).any(axis=0)
            allowed = np.zeros(len(present), bool)
            for a, b in updates:
                allowed[max(0, cols(a, b).start - 3):max(0, cols(a, b).stop + 3)] = True
            stray = np.flatnonzero(present & ~allowed) + left + 2
            check(present.any() and not stray.size, "%s: %d columns in the plot area, %d outside the updates: %s"
                  % (colour, present.sum(), stray.size, stray[:10]))
        elif name in ("solid", "dashed"):
            a, b = float(parts[1]), float(parts[2])
            lo, hi = (float(parts[3]), float(parts[4])) if len(parts) > 4 else (0.0, 1.0)
            band = inner[int(round((1 - hi) * len(inner))):int(round((1 - lo) * len(inner)))]
            present = matches(band[:, cols(a, b)], colour).any(axis=0)
            gaps = int((np.diff(present.astype(int)) == -1).sum())  # runs of missing columns after a present one
            if name == "solid":
                check(present.all(), "%s over t = %g..%g is missing from %d of %d columns (%d gaps): not solid"
                      % (colour, a, b, (~present).sum(), present.size, gaps))
            else:
                check(0.3 <= present.mean() <= 0.9 and gaps >= 8, "%s over t = %g..%g is in %.0f%% of the columns "
                      "with %d gaps: not dashed" % (colour, a, b, 100 * present.mean(), gaps))
        elif name == "vline":
            at = col(float(parts[1])) - left - 2
            height = matches(inner, colour).mean(axis=0)
            best = int(np.argmax(height))
            check(abs(best - at) <= 2 and height[best] >= 0.7, "%s: the tallest column is at x = %d, %.0f%% of the "
                  "height; expected a vertical line at x = %.0f" % (colour, best + left + 2, 100 * height[best],
                                                                    at + left + 2))
        elif name == "note":
            h, w = inner.shape[:2]
            n = matches(inner[int(h * 0.35):int(h * 0.65), int(w * 0.2):int(w * 0.8)], colour).sum()
            check(n >= 20, "%d pixels of %s in the middle of the plot area, expected a note" % (n, colour))
        else:
            sys.exit("plot_check: unknown check %s" % arg)
    for line in failed:
        print(line)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
