// The test support's DDS domain claim: two processes never hold one id.
#include <csignal>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/support/process.h"

namespace hv::testing {
namespace {

// A range of its own (231 is beyond what any test uses), so that this test
// never competes with a daemon test running beside it.
constexpr int kFirst = 231;

TEST(ClaimDomainTest, AnIdHeldByAnotherProcessIsNotGivenOut) {
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // holds one id of the two until killed
    const int id = ClaimDomain(kFirst, 2);
    if (::write(ready[1], &id, sizeof id) != sizeof id) ::_exit(1);
    ::pause();
    ::_exit(0);
  }
  int theirs = -1;
  ASSERT_EQ(::read(ready[0], &theirs, sizeof theirs), static_cast<ssize_t>(sizeof theirs));
  const int mine = ClaimDomain(kFirst, 2);
  EXPECT_NE(mine, theirs);
  EXPECT_EQ(ClaimDomain(kFirst, 2), mine);  // one claim per range and process
  EXPECT_TRUE(mine == kFirst || mine == kFirst + 1);
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  ::close(ready[0]);
  ::close(ready[1]);
}

}  // namespace
}  // namespace hv::testing
