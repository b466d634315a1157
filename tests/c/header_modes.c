/* header_modes.c: rps3.h alone, compiled in every language mode a PLC or legacy tool chain
 * may use (C89, C99, C11, C17, C2x; C++98 to C++20; -pedantic -Wall -Wextra -Werror), by
 * tests/tests/c_header.rs. Valid C89 and C++98 itself: no // comments, declarations first.
 * The typedefs are compile-time assertions (an array of size -1 does not compile): the
 * length macros agree with the structs they describe. */
#include "rps3.h"

#define RPS3_ASSERT(name, cond) typedef char rps3_assert_##name[(cond) ? 1 : -1]

RPS3_ASSERT(params, sizeof(rps3_params) == RPS3_N_PARAMS_ALL * sizeof(double));
RPS3_ASSERT(params_all, RPS3_N_PARAMS_ALL == RPS3_N_PARAMS + RPS3_N_LIMITS);
RPS3_ASSERT(limits, sizeof(rps3_limits) == RPS3_N_LIMITS * sizeof(double));
RPS3_ASSERT(output, sizeof(rps3_output) == RPS3_N_OUTPUTS * sizeof(double));
RPS3_ASSERT(reactions, sizeof(rps3_reactions) == RPS3_N_REACTIONS * sizeof(double));
RPS3_ASSERT(hydraulic, sizeof(rps3_hydraulic_output) == RPS3_N_HYDRAULIC_OUTPUTS * sizeof(double));
RPS3_ASSERT(jacobians, sizeof(rps3_jacobians) == RPS3_N_JACOBIANS * sizeof(double));
RPS3_ASSERT(linearization, sizeof(rps3_linearization) == RPS3_N_LINEARIZATION * sizeof(double));
RPS3_ASSERT(state, RPS3_STATE_LEN == 3 * RPS3_N_DOF);
RPS3_ASSERT(forward_state, RPS3_FORWARD_STATE_LEN == 2 * RPS3_N_DOF);
RPS3_ASSERT(version, RPS3_VERSION_MAJOR >= 0 && RPS3_VERSION_MINOR >= 0 && RPS3_VERSION_PATCH >= 0);

/* Every function's declaration is usable: take its address. */
int rps3_header_modes_check(void);

int rps3_header_modes_check(void) {
    int (*check)(int, int) = rps3_version_check;
    const char *(*describe)(int) = rps3_status_string;
    return check != 0 && describe != 0 && RPS3_OK == 0;
}
