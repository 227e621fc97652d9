// The one file that compiles the Eigen decompositions declared in eigen_instances.h.
#include "amcgen/numerics/eigen_instances.h"

AMCGEN_EIGEN_INSTANCES()
