// FileError (include/pvn3d/error.h): an input or output file that cannot be used. The message
// starts with the path ("PATH: what is wrong"), and path() gives it back to callers that need it
// (the CLI names the option it came from).
#pragma once

#include "pvn3d/error.h"
