#pragma once
// The CHOLMOD state behind CholmodFactorization (its workspace and its simplicial LDLᵀ
// factor), shared by the files that implement the class: cholmod_factorization.cpp (analysis,
// factorization, solves), cholmod_selected_inverse.cpp (the Takahashi recursion by runs) and
// cholmod_row_forms.cpp (what is read from the selected inverse: row forms, factor blocks of
// the hat matrix, products on blocks).
#include <cholmod.h>

#include "imgiv/core/cholmod_factorization.h"

namespace imgiv {

struct CholmodFactorization::Cholmod {
  cholmod_common common;
  cholmod_factor* L = nullptr;
  Cholmod() {
    cholmod_start(&common);
    common.supernodal = CHOLMOD_SIMPLICIAL;  // explicit columns for the Takahashi recursion
    common.final_ll = 0;                     // keep L D Lᵀ
    common.nmethods = 1;
    // Our block-level CAMD ordering is applied before CHOLMOD sees the matrix (P H Pᵀ, see
    // analyze()): CHOLMOD factors it in its natural order, which spares the two permuted
    // transposes (and their allocations) its simplicial path makes at every factorization.
    common.method[0].ordering = CHOLMOD_NATURAL;
    common.postorder = 0;                       // keep the constrained order as given
    common.print = 0;
    common.error_handler = nullptr;
  }
  ~Cholmod() {
    if (L) cholmod_free_factor(&L, &common);
    cholmod_finish(&common);
  }
};

}  // namespace imgiv
