// stages — the four stages of a navigation substep, one file each (feed.cpp, place.cpp,
// relax.cpp, measure.cpp); engine.cpp calls them in order.
#pragma once

#include "cathlab/nav/engine.hpp"
#include "wall.hpp"

namespace cathlab::nav {

// feeds or withdraws elements at the insertion node for the new controls and sets the clamp;
// returns the increment (translation, rotation) of the new insertion node
rod::Vec6 feed(const Model& m, State& st, double inserted_m, double twist_rad);

// guesses the configuration for the insertion increment x1 (paper eqs. 26-30, or rigid/none)
void place(const Model& m, State& st, const rod::Vec6& x1);

// relaxes to equilibrium on elastic + wall energy; returns the rod's status
rod::Status relax(const Model& m, State& st, WallPotential& wall);

// wall distance, normal, contact flag and force per node, midpoint distances, tip vessel;
// fills the geometric fields of st.report
void measure(const Model& m, State& st, const WallPotential& wall);

}  // namespace cathlab::nav
