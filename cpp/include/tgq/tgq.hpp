// The whole public C++ API of tgq in one include. Like every public header it
// needs only the standard library and Eigen; CGAL and GMP stay in libtgq.a.
#pragma once

#include "tgq/batch.hpp"
#include "tgq/contact_wrenches.hpp"
#include "tgq/errors.hpp"
#include "tgq/fingertip_force_set.hpp"
#include "tgq/friction_cone.hpp"
#include "tgq/grasp.hpp"
#include "tgq/grasp_io.hpp"
#include "tgq/grasp_wrench_set.hpp"
#include "tgq/kinematics.hpp"
#include "tgq/object_force_set.hpp"
#include "tgq/polytope.hpp"
#include "tgq/quality.hpp"
#include "tgq/simplify.hpp"
