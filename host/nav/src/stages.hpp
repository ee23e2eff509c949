// stages — the four stages of a navigation substep, one file each (feed.cpp, place.cpp,
// relax.cpp, measure.cpp); engine.cpp calls them in order.
#pragma once

#include "cathlab/nav/engine.hpp"
#include "wall.hpp"

namespace cathlab::nav {

// feeds or withdraws elements at the insertion node for the new controls and sets the clamp;
// returns the increment (translation, rotation) of the new insertion node
rod::Vec6 feed(const Model& m, State& st, double inserted_m, double twist_rad);

// st.rodm's insertion element for st.rod.first / st.first_u_m (and the previous one restored)
void set_insertion_element(const Model& m, State& st);

// guesses the configuration for the insertion increment x1 (predictor, paper eqs. 26-30, or
// rigid/none); `old_first` is the insertion node before feed()
void place(const Model& m, State& st, const rod::Vec6& x1, int old_first);

// the rod's assembly with the Hessian but without the wall (elastic and dead loads): the
// matrix of the tangential placement and of the semi-implicit sweep; d.potential stays as it is
void assemble_elastic(const rod::RodModel& rm, rod::RodData& d);

// the exact move of a stress-free catheter: rigid with the insertion node; true if afterwards
// every wall sample is certainly inside (then the state is an equilibrium, nothing to relax)
bool move_rigidly_if_free(State& st, const WallPotential& wall);

// relaxes to equilibrium on elastic + wall energy (st.rod.potential, the engine's wall); returns
// the rod's status
rod::Status relax(const Model& m, State& st);

// wall distance, normal, contact flag and force per node, midpoint distances, tip vessel;
// fills the geometric fields of st.report
void measure(const Model& m, State& st, const WallPotential& wall);

}  // namespace cathlab::nav
