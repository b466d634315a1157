// header_cpp.cpp: rps3.h compiled as C++ (-std=c++11 -pedantic -Wall -Wextra -Werror) and
// linked against librps3: the extern "C" guards work and the declarations are valid C++.
#include "rps3.h"

#include <cstdio>

int main() {
    rps3_params p;
    const double q[3] = {0.516, 0.0, 0.03}, qd[3] = {0.0, 0.03, 0.0}, qdd[3] = {0.0, 0.0, -0.03};
    double force[3];
    if (rps3_params_paper(&p) != RPS3_OK) {
        return 1;
    }
    int status = rps3_inverse_dynamics(&p, q, qd, qdd, force);
    if (status != RPS3_OK) {
        std::printf("C++: status %d (%s)\n", status, rps3_status_string(status));
        return 1;
    }
    std::printf("C++: F1 = %.11f\n", force[0]);
    return 0;
}
