// Hostile robot files (issue 18): what the fuzzer found and the size caps of the robot loader
// (formulation/include/spatialchain/formulation/limits.h). Each is an error naming the file.
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "common/error_of.h"
#include "spatialchain/formulation/limits.h"
#include "spatialchain/formulation/robot_loader.h"

namespace spatialchain {
namespace {

using testing_util::ErrorOf;

std::string Link(const std::string& name) {
  return "<link name=\"" + name +
         "\"><collision><geometry><box size=\"0.1 0.1 0.1\"/></geometry></collision></link>";
}

std::string Joint(const std::string& name, const std::string& parent, const std::string& child) {
  return "<joint name=\"" + name + "\" type=\"revolute\"><parent link=\"" + parent +
         "\"/><child link=\"" + child +
         "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/>"
         "</joint>";
}

// A joint back to an upper link of the chain: urdfdom accepts it and its link graph has a cycle;
// the loader's walk down the tree recursed until the stack overflowed (SIGSEGV). Found while
// turning the fuzz_urdf leak (urdfdom's cyclic graph, fuzz/lsan.supp) into this test.
TEST(HostileRobot, JointBackToAnUpperLinkIsAnError) {
  const std::string urdf = "<robot name=\"r\">" + Link("a") + Link("b") + Link("c") +
                           Joint("j1", "a", "b") + Joint("j2", "b", "c") + Joint("j3", "c", "b") +
                           "</robot>";
  const std::string e = ErrorOf([&] { ParseRobotModel(urdf, "cyclic.urdf"); });
  EXPECT_NE(e.find("cyclic.urdf: link 'b' is the child of two joints ('j1' and 'j3')"),
            std::string::npos)
      << e;
  // A loop of links apart from the root: each has one parent, yet is its own ancestor.
  const std::string loop = "<robot name=\"r\">" + Link("r") + Link("s") + Link("a") + Link("b") +
                           Joint("j0", "r", "s") + Joint("j1", "a", "b") + Joint("j2", "b", "a") +
                           "</robot>";
  const std::string f = ErrorOf([&] { ParseRobotModel(loop, "loop.urdf"); });
  EXPECT_NE(f.find("loop.urdf"), std::string::npos) << f;
  EXPECT_EQ(f.find("Segmentation"), std::string::npos);
}

// Text cut inside a UTF-8 character: TinyXML (under urdfdom) read past the end of the string
// (fuzz_urdf, ASan heap-buffer-overflow in TiXmlBase::ReadName). Refused before parsing.
TEST(HostileRobot, TextThatIsNotUtf8IsAnError) {
  const std::string base = "<robot name=\"r\">" + Link("a") + "<link name=\"b ";
  for (const std::string& tail : {std::string("\xc2"), std::string("\xe2\x82"),
                                  std::string("\xff</robot>"), std::string(1, '\0')}) {
    const std::string e = ErrorOf([&] { ParseRobotModel(base + tail, "cut.urdf"); });
    EXPECT_NE(
        e.find("cut.urdf: malformed URDF: not UTF-8 text (byte " + std::to_string(base.size())),
        std::string::npos)
        << e;
  }
  // Complete characters pass the check (here inside a comment).
  EXPECT_NO_THROW(ParseRobotModel(
      "<robot name=\"r\"><!-- \xc2\xb1 \xe2\x82\xac -->" + Link("a") + "</robot>", "utf8.urdf"));
}

TEST(HostileRobot, TooManyLinksIsAnError) {
  std::string urdf = "<robot name=\"r\">" + Link("l0");
  for (std::size_t i = 1; i <= kMaxRobotLinks; ++i) {
    urdf += Link("l" + std::to_string(i)) +
            Joint("j" + std::to_string(i), "l" + std::to_string(i - 1), "l" + std::to_string(i));
  }
  urdf += "</robot>";
  const std::string e = ErrorOf([&] { ParseRobotModel(urdf, "long.urdf"); });
  EXPECT_NE(e.find("long.urdf"), std::string::npos) << e;
  EXPECT_NE(e.find("kMaxRobotLinks"), std::string::npos) << e;
}

TEST(HostileRobot, DevicesAreNotReadAsFiles) {
  const std::string e = ErrorOf([] { LoadRobotModel("/dev/zero"); });
  EXPECT_NE(e.find("/dev/zero: not a regular file"), std::string::npos) << e;
  RobotLoadOptions options;
  options.sidecar = "/dev/zero";
  const std::string s = ErrorOf(
      [&] { LoadRobotModel(std::string(SC_SOURCE_DIR) + "/tests/data/test_arm.urdf", options); });
  EXPECT_NE(s.find("/dev/zero: not a regular file"), std::string::npos) << s;
}

}  // namespace
}  // namespace spatialchain
