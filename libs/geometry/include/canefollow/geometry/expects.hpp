#pragma once
// Preconditions a caller guarantees, checked in debug builds only. The libraries' constructors
// state with CF_EXPECTS what validate() (libs/config, the parameter table) has already checked
// of their configuration: the table is the one owner of every key's range and refuses a bad
// value with exit 2; a constructor does not check it a second time. Never on a tick path's
// data: inputs that can be bad at run time are handled, not asserted.
#include <cassert>

/// Asserts `condition` in a debug build; `what` names the rule, e.g. "limits.max_speed_mps > 0".
#define CF_EXPECTS(condition, what) assert((condition) && (what))
