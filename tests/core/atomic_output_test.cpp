#include <gtest/gtest.h>

#include "persuade/core/atomic_output.hpp"
#include "persuade/core/error.hpp"
#include "test_support.hpp"

using persuade::AtomicOutput;
using persuade::testing::TempDir;

TEST(AtomicOutput, NothingAppearsUntilCommit) {
  TempDir dir;
  {
    AtomicOutput out(dir / "result.tsv");
    out.stream() << "partial";
    EXPECT_FALSE(std::filesystem::exists(dir / "result.tsv"));
  }  // abandoned: no commit
  EXPECT_TRUE(dir.files().empty());
  {
    AtomicOutput out(dir / "result.tsv");
    out.stream() << "complete\n";
    out.commit();
  }
  EXPECT_EQ(dir.files(), std::vector<std::string>{"result.tsv"});
  EXPECT_EQ(persuade::testing::read_text(dir / "result.tsv"), "complete\n");
}

TEST(AtomicOutput, MissingDirectoryIsARunError) {
  TempDir dir;
  EXPECT_THROW(AtomicOutput(dir / "no/such/dir/x.png"), persuade::RunError);
}

TEST(Sha256, MatchesTheKnownDigestOfAbc) {
  EXPECT_EQ(persuade::sha256_hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}
