#pragma once
// The robustness campaign's shards and report (issue 12 item 6, `amcgen campaign`, `amcgen campaign-merge`).
//
// A shard file DIR/shard-K-of-N.jsonl holds one JSON object per line: first the header
// {"campaign": {..., "shard": {"k": K, "n": N}}}, then one line per run of the shard (fly_run, campaign_run.h)
// in run order. merge_shards joins the shards of DIR; write_campaign writes DIR/campaign.json (the header
// without its shard, the summary and every run in run order: the same bytes however the runs were sharded),
// DIR/campaign.md and its plot.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace amcgen::cli {

/// "shard-K-of-N.jsonl".
std::string shard_file_name(int k, int n);

struct CampaignData {
  nlohmann::json header;             ///< the shards' common header, without "shard"
  std::vector<nlohmann::json> runs;  ///< run 0 .. runs - 1, in order
};

/// Reads every DIR/shard-*-of-*.jsonl and checks that they make one campaign: equal headers but for the
/// shard, the same N, every K of 1..N once, each file's runs the ones shard_runs gives it, each run's seed
/// the header's, every run index 0 .. runs - 1 exactly once. Throws InputError(file, line, key, why)
/// naming the first fault (no shard files; a line that is not JSON; a missing or repeated shard or run).
CampaignData merge_shards(const std::string& dir);

/// The summary of campaign.json: per controller the runs passed and the pass rate, per leg its passes and
/// the runs failing each criterion, and the worst runs (diverged first, then by score, then by index)
/// with their seeds, samples and replay commands.
nlohmann::json campaign_summary(const CampaignData& d, int worst = 5);

/// Writes DIR/campaign.json ({campaign: header, summary, plots, runs}), DIR/campaign.md and the plot
/// DIR/campaign_scores.png (with its data campaign_runs.dat and script campaign_scores.gp). Returns the
/// plot's warning ("" when drawn).
std::string write_campaign(const CampaignData& d, const std::string& dir);

/// The command that flies run `run` of the campaign alone: amcgen campaign SPEC --seed S --run I --duration D
/// [--controller PKG].
std::string replay_command(const nlohmann::json& header, std::uint64_t run);

}  // namespace amcgen::cli
