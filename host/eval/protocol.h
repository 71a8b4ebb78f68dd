#pragma once
// The held-out protocol: does a method give a style to a content it never saw performed in it?
// The contents with real takes in all of a model's styles are dealt into folds; for each fold a
// model trained without those contents' styled takes (their neutral takes stay) generates each
// of them with style clips of other contents, and is scored by recognizers that never saw the
// withheld takes either. On Bandai-Namco-1 the styles are the paper's four emotions.
#include <string>
#include <vector>

#include "host/eval/real_clips.h"
#include "host/run/generation.h"

namespace emovae::eval {

struct Fold {
  uint32_t number = 0;
  std::vector<std::string> contents;  // whose styled takes are withheld
};

// The contents with takes in every one of `styles`, sorted, dealt round-robin into `count` folds
// (fewer when there are fewer contents): with 10 contents and 5 folds, {1st, 6th}, {2nd, 7th}, ...
std::vector<Fold> held_out_folds(const motion::DatasetIndex& index, const data::StyleNames& styles, uint32_t count);

// Whether clip i is withheld in the fold: a take of one of its contents in a style of
// real.styles() other than the neutral one.
bool withheld(const RealClips& real, size_t clip, const Fold& fold);

// Each fold content's first neutral take with every style clip of the other styles that is not
// withheld.
std::vector<run::GenerationJob> held_out_jobs(const motion::DatasetIndex& index, const data::StyleNames& styles,
                                              const Fold& fold, float alpha);

}  // namespace emovae::eval
