// src/core/fault.h: fault injection for tests: VKPRT_FAULT names the points that fail, so that a test can make a
// healthy machine act like a failing one. Its value is a comma-separated list of POINT or POINT@N (N >= 1,
// default 1): the point fails from its Nth hit on. Points:
//  - device-lost: vk::Context::submit and wait (and what waits on the device) report VK_ERROR_DEVICE_LOST from
//    the Nth submit on, as a driver does once a device is lost (every later submit and wait fails too);
//  - device-lost-in-update: the Nth frame (Session::frame) that an update runs in loses the device (as above);
//  - kill-before-rename: writeFileAtomically kills the process (SIGKILL) after the temporary file is written and
//    synced, before the rename, the Nth time it gets there: a crash at the worst moment for the file on disk.
// Unset (the normal case), hit() is one load of a cached flag. Not thread-safe for one point hit from two threads.
#pragma once

#include <string_view>

namespace vkprt::fault {

// Whether `point` fails at this hit (counting this one); once it has, every later hit fails too.
bool hit(std::string_view point);

} // namespace vkprt::fault
