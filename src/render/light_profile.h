#pragma once
// The moiré lights' hotspot (issue 4's realistic lights): a light's radiance tilted across its
// disc as exp(κ·s), s the coordinate along the hotspot's direction in units of the radius, so
// that the brightness centroid sits at a given fraction of the radius. Shared by the full and
// the loop renderer. Reentrant (pure functions).
namespace deckhand::render {

// Centroid (as a fraction of the radius) and mean of exp(κ·s) over the unit disc.
void tilt_moments(double kappa, double& centroid, double& mean);
// κ whose tilted profile puts the brightness centroid at `fraction` of the radius.
double kappa_for_centroid(double fraction);

}  // namespace deckhand::render
