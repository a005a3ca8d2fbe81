#pragma once
// Exact 2-D orientation predicate. Point location decides on which side of an edge a point
// lies; rounding must not be allowed to put a point on a shared edge outside both cells, so
// the sign is computed exactly (a floating-point filter first, an exact expansion sum when the
// filter cannot decide).

namespace tubebed::mesh {

// Sign of the signed area of triangle (a, b, c): +1 if c lies to the left of a→b
// (counter-clockwise), -1 if to the right, 0 if the three points are exactly collinear.
int orient2d(double ax, double ay, double bx, double by, double cx, double cy);

} // namespace tubebed::mesh
