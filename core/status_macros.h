// RETURN_IF_ERROR and ASSIGN_OR_RETURN: abseil 20220623 (Debian 12) has no
// status macros of its own.
#ifndef CARNET_CORE_STATUS_MACROS_H_
#define CARNET_CORE_STATUS_MACROS_H_

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define CARNET_CONCAT_INNER_(a, b) a##b
#define CARNET_CONCAT_(a, b) CARNET_CONCAT_INNER_(a, b)

// Returns the status of `expr` from the enclosing function if it is not OK.
#define RETURN_IF_ERROR(expr)                                 \
  do {                                                        \
    const ::absl::Status carnet_status_ = (expr);             \
    if (!carnet_status_.ok()) return carnet_status_;          \
  } while (0)

// `ASSIGN_OR_RETURN(auto x, F());` assigns the value of a StatusOr or returns
// its error from the enclosing function.
#define ASSIGN_OR_RETURN(lhs, expr) \
  CARNET_ASSIGN_OR_RETURN_IMPL_(CARNET_CONCAT_(carnet_statusor_, __LINE__), lhs, expr)

#define CARNET_ASSIGN_OR_RETURN_IMPL_(statusor, lhs, expr) \
  auto statusor = (expr);                                  \
  if (!statusor.ok()) return std::move(statusor).status(); \
  lhs = std::move(statusor).value()

#endif  // CARNET_CORE_STATUS_MACROS_H_
