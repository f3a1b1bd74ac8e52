// The default data set, generated once: the paper's counts, splits, and that every
// reference passes the referential check.
#include <gtest/gtest.h>

#include "aben/data/dataset.hpp"
#include "aben/data/simulated_dataset.hpp"
#include "aben/sim/instruction_writer.hpp"
#include "aben/sim/referential.hpp"
#include "test_dirs.hpp"

namespace aben::data {
namespace {

TEST(FullDataset, PaperCountsSplitsAndReferences) {
  testing::TempDir dir("full_dataset");
  const SimulationConfig cfg;  // the defaults: 308 images
  const auto summary = simulate_dataset(cfg, dir.path());
  const auto ds = load_dataset(dir.path());
  EXPECT_EQ(ds.images().size(), 308u);
  EXPECT_EQ(ds.samples().size(), 1099u);
  EXPECT_EQ(ds.num_pairs(), 2865u);
  EXPECT_EQ(ds.num_pairs(Split::kTrain), 2295u);
  EXPECT_EQ(ds.num_pairs(Split::kVal), 264u);
  EXPECT_EQ(ds.num_pairs(Split::kTest), 306u);
  int ambiguous = 0, failures = 0;
  for (const auto& s : ds.samples()) {
    const auto& scene = *ds.image_of(s).scene;
    ambiguous += sim::type_ambiguous(scene, s.target_id) ? 1 : 0;
    for (const auto& r : s.references) {
      const auto c = sim::check_reference(scene, s.target_id, r);
      if (!c.passes && ++failures < 10) ADD_FAILURE() << s.id << ": " << r << ": " << c.reason;
    }
  }
  EXPECT_EQ(failures, 0);
  EXPECT_GE(ambiguous, 0.4 * 1099) << "the type alone must be ambiguous for at least 40% of the targets";
  EXPECT_NEAR(summary.type_ambiguous_share, ambiguous / 1099.0, 1e-9);
}

}  // namespace
}  // namespace aben::data
