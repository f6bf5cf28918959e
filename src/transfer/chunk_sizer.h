// src/transfer/chunk_sizer.h: how much of an offline bake goes into each submit: enough that the submits'
// overhead stays small, little enough that each one's device time stays near a target, so that a bake of any
// length is many short submits, each waited for under the Context's hang guard, checked for a stop and reported.
//  - Work is counted in cost units (TransferPass::bake: vertex samples). A chunk takes whole work items while
//    they fit budget(), and at least one whatever its cost.
//  - The first budget is `firstCost` (one small item: its time measures the device). After each chunk the
//    budget is the chunk's rate times the target, but at most kMaxGrowth times the chunk just measured (a
//    short chunk, dominated by the submit's overhead, underrates the device); a slow chunk shrinks the next
//    one at once.
//  - A target of infinity means no limit: the first budget is infinite (everything in one submit).
#pragma once

namespace vkprt::transfer {

class ChunkSizer {
public:
    static constexpr double kMaxGrowth = 4.0;

    ChunkSizer(double targetSeconds, double firstCost);
    double budget() const { return budget_; }
    // A chunk of `cost` took `seconds` (the submit and its wait).
    void measured(double cost, double seconds);

private:
    double targetSeconds_ = 0.0;
    double budget_ = 0.0;
};

} // namespace vkprt::transfer
