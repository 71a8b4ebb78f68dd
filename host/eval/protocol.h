#pragma once
// The held-out protocol: does a method give the emotion to a content it never saw performed
// emotionally? The contents with real takes in all four emotions are dealt into folds; for each
// fold a model trained without those contents' emotional takes (their normal takes stay)
// generates each of them with style clips of other contents, and is scored by recognizers that
// never saw the withheld takes either.
#include <string>
#include <vector>

#include "host/eval/real_clips.h"
#include "host/run/generation.h"

namespace emovae::eval {

struct Fold {
  uint32_t number = 0;
  std::vector<std::string> contents;  // whose emotional takes are withheld
};

// The contents with emotional takes, sorted, dealt round-robin into `count` folds (fewer when
// there are fewer contents): with 10 contents and 5 folds, {1st, 6th}, {2nd, 7th}, ...
std::vector<Fold> held_out_folds(const motion::DatasetIndex& index, uint32_t count);

// Whether clip i is withheld in the fold: an angry, happy, sad or tired take of one of its contents.
bool withheld(const RealClips& real, size_t clip, const Fold& fold);

// Each fold content's first normal take with every style clip of the four emotions that is not
// withheld.
std::vector<run::GenerationJob> held_out_jobs(const motion::DatasetIndex& index, const Fold& fold, float alpha);

}  // namespace emovae::eval
