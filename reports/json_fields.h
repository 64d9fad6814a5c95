// Forwards to core/json_fields.h, the one strict JSON reader. Kept only
// because experiments/planner.cc includes it while the planner is being
// rewritten (issue 17); new code includes core/json_fields.h.
#ifndef CARNET_REPORTS_JSON_FIELDS_H_
#define CARNET_REPORTS_JSON_FIELDS_H_

#include "core/json_fields.h"

namespace carnet::reports {
using carnet::JsonFields;
}  // namespace carnet::reports

#endif  // CARNET_REPORTS_JSON_FIELDS_H_
