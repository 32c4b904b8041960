// The field lists of settings structs (common/fields.hpp): ranges, messages that name the
// dotted key, nested structs and lists, relations.
#include <gtest/gtest.h>

#include "spidar/common/fields.hpp"

namespace spidar {
namespace {

enum class Colour { Red, Green };

struct Inner {
  double gain = 1.0;
  int count = 1;
  template <class V>
  static void fields(V&& v) {
    v(&Inner::gain, {"gain", "N/m", positive(), "a gain"});
    v(&Inner::count, {"count", "", at_least(1), "a count"});
  }
};

struct Outer {
  double dt = 1e-3;
  double duration = 0.0;
  double low = 0.0, high = 1.0;
  bool flag = false;
  Colour colour = Colour::Red;
  Eigen::Vector3d k = Eigen::Vector3d::Ones();
  Inner inner;
  std::vector<Inner> items = {Inner(), Inner()};
  template <class V>
  static void fields(V&& v) {
    v(&Outer::dt, {"dt", "s", positive(), "physics step"});
    v(&Outer::duration, {"duration", "s", non_negative().with_inf().noting("0: no limit"), "limit"});
    v(&Outer::low, {"low", "", finite(), "lower"});
    v(&Outer::high, {"high", "", finite(), "upper"});
    v(&Outer::flag, {"flag", "", any(), "a switch"});
    v(&Outer::colour, {"colour", "", any(), "an enum"});
    v(&Outer::k, {"k", "1/s", non_negative(), "gains"});
    v(&Outer::inner, {"inner", "", any(), "a nested table"});
    v(&Outer::items, {"items", "", any(), "a list of tables"});
  }
  void check_relations(const std::string& prefix) const {
    if (high < low) refuse_field(prefix + "high", high, "", "at least low = " + value_text(low));
  }
};

std::string message_of(const Outer& o, const std::string& prefix = "") {
  try {
    validate_fields(o, prefix);
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

TEST(Fields, DetectsSettingsStructs) {
  EXPECT_TRUE(is_settings<Outer>);
  EXPECT_TRUE(is_settings<Inner>);
  EXPECT_FALSE(is_settings<double>);
  EXPECT_TRUE(is_settings_list<std::vector<Inner>>::value);
  EXPECT_FALSE(is_settings_list<std::vector<double>>::value);
}

TEST(Fields, RangesSayWhatTheyAllow) {
  EXPECT_EQ(positive().describe(), "> 0 and finite");
  EXPECT_EQ(non_negative().describe(), ">= 0 and finite");
  EXPECT_EQ(at_least(1).describe(true), ">= 1");
  EXPECT_EQ(closed(0.0, 0.5).describe(), "in [0, 0.5]");
  EXPECT_EQ(open_low(0.0, 885.0).describe(), "in (0, 885]");
  EXPECT_EQ(open_high(0.0, 1.0).describe(), "in [0, 1)");
  EXPECT_EQ(finite().describe(), "finite");
  EXPECT_EQ(non_negative().with_inf().noting("0: none").describe(), ">= 0 (inf: without end) (0: none)");
  EXPECT_FALSE(positive().contains(0.0));
  EXPECT_FALSE(positive().contains(std::nan("")));
  EXPECT_FALSE(positive().contains(Range::kInf));
  EXPECT_TRUE(non_negative().with_inf().contains(Range::kInf));
  EXPECT_FALSE(non_negative().with_inf().contains(-Range::kInf));
  EXPECT_FALSE(open_high(0.0, 1.0).contains(1.0));
  EXPECT_TRUE(any().contains(std::nan("")));
}

TEST(Fields, RangesWrittenAsTextParseToTheSameRanges) {
  EXPECT_EQ(Range("> 0").describe(), "> 0 and finite");
  EXPECT_EQ(Range(">= 0").describe(), ">= 0 and finite");
  EXPECT_EQ(Range(">= 1").describe(true), ">= 1");
  EXPECT_EQ(Range("[0, 0.5]; 0: none").describe(), "in [0, 0.5] (0: none)");
  EXPECT_EQ(Range("(0, 885]").describe(), "in (0, 885]");
  EXPECT_EQ(Range("[0, 1)").describe(), "in [0, 1)");
  EXPECT_EQ(Range("<= 2").describe(), "<= 2 and finite");
  EXPECT_EQ(Range("finite").describe(), "finite");
  EXPECT_EQ(Range(">= 0 or inf; 0: no limit").describe(), ">= 0 (inf: without end) (0: no limit)");
  EXPECT_FALSE(Range("any").checked);
  EXPECT_TRUE(Range("finite or inf").contains(Range::kInf));
  EXPECT_FALSE(Range("(0, 1)").contains(1.0));
  EXPECT_FALSE(Range("(0, 1)").contains(0.0));
  for (const char* bad : {"", "positive", "> x", "[0 1]", ">= 1 or", "(0, 1"}) EXPECT_THROW(Range{bad}, std::logic_error) << bad;
}

TEST(Fields, TheFirstValueOutOfItsRangeIsNamedByItsKey) {
  EXPECT_EQ(message_of(Outer()), "");
  Outer o;
  o.dt = -1.0;
  EXPECT_EQ(message_of(o, "sim."), "sim.dt = -1 s must be > 0 and finite");
  o = Outer();
  o.duration = std::nan("");
  EXPECT_EQ(message_of(o), "duration = nan s must be >= 0 (inf: without end) (0: no limit)");
  o = Outer();
  o.k.y() = -2.0;
  EXPECT_EQ(message_of(o, "gains."), "gains.k = [1 -2 1] 1/s must be >= 0 and finite (each component)");
  o = Outer();
  o.inner.count = 0;
  EXPECT_EQ(message_of(o, "sim."), "sim.inner.count = 0 must be >= 1");
  o = Outer();
  o.items[1].gain = 0.0;
  EXPECT_EQ(message_of(o), "items[1].gain = 0 N/m must be > 0 and finite");
}

TEST(Fields, RelationsComeAfterTheRanges) {
  Outer o;
  o.low = 2.0;
  EXPECT_EQ(message_of(o, "x."), "x.high = 1 must be at least low = 2");
  o.dt = 0.0;  // a range fails first
  EXPECT_EQ(message_of(o, "x."), "x.dt = 0 s must be > 0 and finite");
}

TEST(Fields, VisitorsSeeEveryFieldInOrder) {
  std::vector<std::string> names;
  Outer::fields([&](auto, const Field& f) { names.push_back(f.name); });
  EXPECT_EQ(names, (std::vector<std::string>{"dt", "duration", "low", "high", "flag", "colour", "k", "inner", "items"}));
}

}  // namespace
}  // namespace spidar
