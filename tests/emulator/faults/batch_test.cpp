// SPDX-License-Identifier: MIT
// The batch unit under campaigns (and populations): a Slurm array task's shard from its
// environment, the exact replay command read back by a real shell, completeness, --keep,
// the executor's resume (counted by the children it starts), JUnit text, the scheduler's
// scontrol lines, the job array's script.
#include "halemu/emu/app/batch.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <memory>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <map>
#include <sstream>

#include "halemu/emu/app/campaign.hpp"
#include "halemu/emu/app/slurm.hpp"

#include <yaml-cpp/yaml.h>

namespace halemu::emu::batch {
namespace {

namespace fs = std::filesystem;

Environment Env(const std::map<std::string, std::string>& vars) {
  auto copy = std::make_shared<std::map<std::string, std::string>>(vars);
  return [copy](const char* name) -> const char* {
    const auto it = copy->find(name);
    return it == copy->end() ? nullptr : it->second.c_str();
  };
}

std::string TempDir(const std::string& name) {
  const std::string d = fs::temp_directory_path().string() + "/halemu-batch-test-" +
                        std::to_string(getpid()) + "-" + name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(BatchShard, ASlurmArrayTaskTakesItsPositionInTheArray) {
  Shard s;
  std::string error;
  // --array=0-3: ids 0..3 are shards 1..4 of 4
  for (int id = 0; id < 4; ++id) {
    ASSERT_TRUE(ShardFromSlurm(Env({{"SLURM_ARRAY_TASK_ID", std::to_string(id)},
                                    {"SLURM_ARRAY_TASK_MIN", "0"},
                                    {"SLURM_ARRAY_TASK_COUNT", "4"}}),
                               &s, &error))
        << error;
    EXPECT_EQ(s.index, id + 1);
    EXPECT_EQ(s.count, 4);
    EXPECT_TRUE(s.from_slurm);
  }
  // --array=1-20: id 20 is shard 20/20; --array=0-38:2 (20 tasks): id 6 is the 4th
  ASSERT_TRUE(ShardFromSlurm(Env({{"SLURM_ARRAY_TASK_ID", "20"},
                                  {"SLURM_ARRAY_TASK_MIN", "1"},
                                  {"SLURM_ARRAY_TASK_COUNT", "20"}}),
                             &s, &error));
  EXPECT_EQ(s.Text(), "20/20");
  ASSERT_TRUE(ShardFromSlurm(Env({{"SLURM_ARRAY_TASK_ID", "6"},
                                  {"SLURM_ARRAY_TASK_MIN", "0"},
                                  {"SLURM_ARRAY_TASK_STEP", "2"},
                                  {"SLURM_ARRAY_TASK_COUNT", "20"}}),
                             &s, &error));
  EXPECT_EQ(s.Text(), "4/20");
  // not an array task, or an id off the array's grid: an error naming what is wrong
  EXPECT_FALSE(ShardFromSlurm(Env({}), &s, &error));
  EXPECT_NE(error.find("SLURM_ARRAY_TASK_ID is not set"), std::string::npos) << error;
  EXPECT_FALSE(ShardFromSlurm(Env({{"SLURM_ARRAY_TASK_ID", "7"},
                                   {"SLURM_ARRAY_TASK_MIN", "0"},
                                   {"SLURM_ARRAY_TASK_STEP", "2"},
                                   {"SLURM_ARRAY_TASK_COUNT", "20"}}),
                              &s, &error));
  EXPECT_FALSE(ShardFromSlurm(Env({{"SLURM_ARRAY_TASK_ID", "x"},
                                   {"SLURM_ARRAY_TASK_MIN", "0"},
                                   {"SLURM_ARRAY_TASK_COUNT", "2"}}),
                              &s, &error));
  EXPECT_NE(error.find("SLURM_ARRAY_TASK_ID='x'"), std::string::npos) << error;
  // an explicit i/n wins over the environment
  ASSERT_TRUE(ResolveShard("2/5", true, Env({{"SLURM_ARRAY_TASK_ID", "0"}}), &s, &error));
  EXPECT_EQ(s.Text(), "2/5");
  EXPECT_FALSE(s.from_slurm);
}

TEST(BatchShard, ShardFoldersArePaddedToTheCount) {
  Shard s;
  s.index = 7;
  s.count = 20;
  EXPECT_EQ(ExpandShardPattern("out/shards/{shard}", s), "out/shards/07");
  s.count = 100;
  s.index = 12;
  EXPECT_EQ(ExpandShardPattern("{shard}-{shard}", s), "012-012");
  EXPECT_EQ(ExpandShardPattern("plain", s), "plain");
}

// what a POSIX shell makes of `command`'s words after the first (printf one a line)
std::vector<std::string> ShellWords(const std::string& command) {
  const std::string script = "set -- " + command + "; shift; for a in \"$@\"; do printf '%s\\n' \"$a\"; done";
  std::FILE* p = popen(("/bin/sh -c " + ShellQuote(script)).c_str(), "r");
  std::string out;
  char buffer[4096];
  size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, p)) > 0) out.append(buffer, n);
  pclose(p);
  std::vector<std::string> words;
  std::stringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) words.push_back(line);
  return words;
}

TEST(BatchReplay, TheReplayCommandIsExactlyWhatRuns) {
  // a campaign's run_args, --stop-grace-ms and --startup-timeout-ms among them, and a fault
  // and a folder that need quoting
  const std::string dir = std::string(HALEMU_WORLDS_DIR) + "/campaigns";
  const Campaign c = ParseCampaign(
      "scenarios: [../faults/seated.yaml]\nnominal: true\n"
      "run_args: [--stop-grace-ms, '20000', --startup-timeout-ms, '60000', "
      "\"--firmware-arg=--watchdog-ms=20000\"]\n"
      "faults:\n  - {id: S2, target: knee_l, offset_deg: 15}\n",
      dir + "/test.yaml");
  const auto runs = ExpandCampaign(c);
  const auto batch = CampaignBatch(c, runs, "");
  ASSERT_EQ(batch.size(), 2U);
  const BatchRun& b = batch[1];
  const std::string out = "/tmp/a folder/it's/runs/" + b.id;
  const std::vector<std::string> words = ShellWords(ReplayCommand("/opt/halemu/bin/halemu", b, out));
  std::vector<std::string> expected = b.args;
  expected.push_back("--out");
  expected.push_back(out);
  EXPECT_EQ(words, expected);
  // and those arguments are the campaign's, in order
  const std::vector<std::string> head{"run",        runs[1].scenario, "--seed",
                                      "1",          "--bus",          "shm",
                                      "--no-progress", "--cpu", "same", "--stop-grace-ms", "20000",
                                      "--startup-timeout-ms", "60000",
                                      "--firmware-arg=--watchdog-ms=20000", "--fault",
                                      "id=S2,target=knee_l,offset_deg=15"};
  EXPECT_EQ(b.args, head);
}

TEST(BatchReplay, LockstepRunsGetTheSharedMemoryBusRealtimeRunsTheUserspaceHub) {
  // each run its own bus: a memfd (shm) in lockstep; the hub in realtime, however written
  const std::string dir = std::string(HALEMU_WORLDS_DIR) + "/campaigns";
  auto bus_of = [&](const std::string& run_args) {
    const Campaign c = ParseCampaign("scenarios: [../faults/seated.yaml]\nnominal: true\n" +
                                         run_args + "faults:\n  - {id: S2, target: knee_l}\n",
                                     dir + "/test.yaml");
    const auto batch = CampaignBatch(c, ExpandCampaign(c), "");
    std::string bus;
    for (const BatchRun& b : batch) {
      for (size_t i = 0; i + 1 < b.args.size(); ++i) {
        if (b.args[i] == "--bus") bus += b.args[i + 1] + ";";
      }
    }
    return bus;
  };
  EXPECT_EQ(bus_of(""), "shm;shm;");
  EXPECT_EQ(bus_of("run_args: [--mode, lockstep]\n"), "shm;shm;");
  EXPECT_EQ(bus_of("run_args: [--mode, realtime]\n"), "userspace;userspace;");
  EXPECT_EQ(bus_of("run_args: [--mode=realtime]\n"), "userspace;userspace;");
}

TEST(BatchReplay, LockstepRunsShareOneCoreEachUnlessTheCampaignPlacesThem) {
  // each lockstep job's pair on one core (--cpu same: the core others left most idle); a
  // campaign's own --cpu, and realtime runs, are left alone
  const std::string dir = std::string(HALEMU_WORLDS_DIR) + "/campaigns";
  auto cpu_of = [&](const std::string& run_args) {
    const Campaign c = ParseCampaign("scenarios: [../faults/seated.yaml]\nnominal: true\n" +
                                         run_args + "faults:\n  - {id: S2, target: knee_l}\n",
                                     dir + "/test.yaml");
    std::string cpu;
    for (const BatchRun& b : CampaignBatch(c, ExpandCampaign(c), "")) {
      for (size_t i = 0; i < b.args.size(); ++i) {
        if (b.args[i] == "--cpu" && i + 1 < b.args.size()) cpu += b.args[i + 1] + ";";
        if (b.args[i].rfind("--cpu=", 0) == 0) cpu += b.args[i].substr(6) + ";";
      }
    }
    return cpu;
  };
  EXPECT_EQ(cpu_of(""), "same;same;");
  EXPECT_EQ(cpu_of("run_args: [--cpu, split]\n"), "split;split;");
  EXPECT_EQ(cpu_of("run_args: [--cpu=none]\n"), "none;none;");
  EXPECT_EQ(cpu_of("run_args: [--mode, realtime]\n"), "");
}

TEST(BatchRuns, CompleteMeansASummaryThatWasNotInterrupted) {
  const std::string d = TempDir("complete");
  EXPECT_FALSE(RunComplete(d));
  Write(d + "/summary.json", "{\"pass\": false, \"interrupted\": true}");
  EXPECT_FALSE(RunComplete(d));
  Write(d + "/summary.json", "{\"pass\": false, \"interrupted\": false}");
  EXPECT_TRUE(RunComplete(d));
  Write(d + "/summary.json", "{\"pass\": tr");
  EXPECT_FALSE(RunComplete(d));
  fs::remove_all(d);
}

TEST(BatchRuns, KeepDecidesWhatStaysBesidesTheSummary) {
  const std::string d = TempDir("keep");
  const std::vector<std::string> bulky{"trace.csv", "can.log", "report.html", "firmware.stderr"};
  auto make = [&] {
    fs::create_directories(d + "/r");
    for (const char* f : {"summary.json", "firmware.yaml", "trace.csv", "can.log", "report.html",
                          "firmware.stderr"}) {
      Write(d + "/r/" + f, "x");
    }
    Write(d + "/r.log", "x");
  };
  auto left = [&] {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(d + "/r")) names.push_back(e.path().filename());
    if (fs::exists(d + "/r.log")) names.push_back("r.log");
    std::sort(names.begin(), names.end());
    return names;
  };
  const std::vector<std::string> all{"can.log",     "firmware.stderr", "firmware.yaml",
                                     "report.html", "summary.json",    "trace.csv", "r.log"};
  const std::vector<std::string> summary_only{"firmware.yaml", "summary.json"};
  auto sorted = [](std::vector<std::string> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  make();
  ApplyKeep(d + "/r", true, Keep::kAll);
  EXPECT_EQ(left(), sorted(all));
  ApplyKeep(d + "/r", false, Keep::kFailing);  // a failing run keeps everything
  EXPECT_EQ(left(), sorted(all));
  ApplyKeep(d + "/r", true, Keep::kFailing);
  EXPECT_EQ(left(), summary_only);
  make();
  ApplyKeep(d + "/r", false, Keep::kNone);
  EXPECT_EQ(left(), summary_only);
  Keep k;
  std::string error;
  EXPECT_TRUE(ParseKeep("failing", &k, &error));
  EXPECT_EQ(k, Keep::kFailing);
  EXPECT_FALSE(ParseKeep("some", &k, &error));
  fs::remove_all(d);
}

TEST(BatchRuns, ResumeRunsOnlyWhatIsNotComplete) {
  // the "halemu" is a shell that counts its starts and leaves a summary.json in --out
  const std::string d = TempDir("resume");
  std::vector<BatchRun> runs;
  for (int i = 0; i < 4; ++i) {
    BatchRun r;
    r.index = i;
    r.id = "r" + std::to_string(i);
    r.args = {"-c",
              "echo x >> '" + d + "/starts'; mkdir -p \"$2\"; "
              "printf '{\"pass\": %s, \"interrupted\": false, \"wall_time_s\": 0.25}' " +
                  std::string(i == 2 ? "false" : "true") + " > \"$2/summary.json\"",
              "sh"};
    runs.push_back(r);
  }
  ExecuteOptions opt;
  opt.self_path = "/bin/sh";
  opt.out_dir = d;
  opt.jobs = 2;
  opt.progress = false;
  auto starts = [&] {
    std::ifstream in(d + "/starts");
    int n = 0;
    std::string line;
    while (std::getline(in, line)) ++n;
    return n;
  };
  std::map<std::string, RunOutcome> seen;
  auto record = [&](const RunOutcome& o) { seen[o.run->id] = o; };
  ASSERT_TRUE(ExecuteRuns(runs, opt, record));
  EXPECT_EQ(starts(), 4);
  ASSERT_EQ(seen.size(), 4U);
  for (const auto& [id, o] : seen) {
    EXPECT_FALSE(o.resumed) << id;
    EXPECT_EQ(o.exit_code, 0) << id;
    EXPECT_EQ(o.dir, d + "/runs/" + id);
  }
  // one run lost its summary, one was interrupted: resume reruns those two only
  fs::remove(d + "/runs/r1/summary.json");
  Write(d + "/runs/r3/summary.json", "{\"pass\": true, \"interrupted\": true}");
  seen.clear();
  opt.resume = true;
  ASSERT_TRUE(ExecuteRuns(runs, opt, record));
  EXPECT_EQ(starts(), 6);
  EXPECT_TRUE(seen.at("r0").resumed);
  EXPECT_FALSE(seen.at("r1").resumed);
  EXPECT_TRUE(seen.at("r2").resumed);
  EXPECT_FALSE(seen.at("r3").resumed);
  // a resumed run's exit code and wall time come from its summary
  EXPECT_EQ(seen.at("r2").exit_code, 1);
  EXPECT_DOUBLE_EQ(seen.at("r0").wall_s, 0.25);
  fs::remove_all(d);
}

TEST(BatchJUnit, OneCasePerRunWithFailuresAndErrorsCounted) {
  std::vector<JUnitCase> cases(3);
  cases[0].name = "r0000 nominal";
  cases[0].classname = "campaign.ci.nominal";
  cases[0].time_s = 1.5;
  cases[1].name = "r0001 <S2> & \"q\"";
  cases[1].result = JUnitCase::Result::kFailure;
  cases[1].message = "no_fall";
  cases[1].text = "replay: halemu run 'a b'";
  cases[2].name = "r0002";
  cases[2].result = JUnitCase::Result::kError;
  cases[2].message = "not run: shard 2/2 CANCELLED";
  const std::string x = JUnitXml("halemu campaign ci", cases);
  EXPECT_NE(x.find("tests=\"3\" failures=\"1\" errors=\"1\" time=\"1.500\""), std::string::npos) << x;
  EXPECT_NE(x.find("name=\"r0001 &lt;S2&gt; &amp; &quot;q&quot;\""), std::string::npos) << x;
  EXPECT_NE(x.find("<failure message=\"no_fall\" type=\"failure\">replay: halemu run &apos;a b&apos;</failure>"),
            std::string::npos)
      << x;
  EXPECT_NE(x.find("<error message=\"not run: shard 2/2 CANCELLED\""), std::string::npos) << x;
  EXPECT_NE(x.find("<testcase name=\"r0000 nominal\" classname=\"campaign.ci.nominal\" time=\"1.500\"/>"),
            std::string::npos)
      << x;
}

TEST(BatchSlurm, ScontrolLinesGiveEveryTaskItsState) {
  const std::string text =
      "JobId=5 ArrayJobId=3 ArrayTaskId=2 JobName=halemu-ci UserId=root(0) JobState=CANCELLED "
      "Reason=None Dependency=(null) ExitCode=0:15\n"
      "JobId=3 ArrayJobId=3 ArrayTaskId=4-6%2 JobName=halemu-ci JobState=PENDING "
      "Reason=JobArrayTaskLimit ExitCode=0:0\n"
      "JobId=9 JobName=merge JobState=PENDING Reason=Dependency\n";
  const auto tasks = slurm::ParseScontrol(text);
  ASSERT_EQ(tasks.size(), 4U);
  EXPECT_EQ(tasks.at(2).state, "CANCELLED");
  EXPECT_EQ(tasks.at(2).reason, "");
  EXPECT_EQ(tasks.at(2).exit_code, "0:15");
  for (int id : {4, 5, 6}) {
    EXPECT_EQ(tasks.at(id).state, "PENDING");
    EXPECT_EQ(tasks.at(id).reason, "JobArrayTaskLimit");
  }
}

TEST(BatchSlurm, TheArrayScriptRunsEachShardOnTheSharedFolder) {
  slurm::ArrayJob job;
  job.name = "ci";
  job.out_dir = "/shared/ci";
  job.tasks = 4;
  job.matrix_runs = 52;
  job.cpus_per_task = 2;
  job.partition = "short";
  job.time = "0:30:00";
  job.sbatch_args = {"--account=lab"};
  job.setup = {"module load halemu"};
  job.task_command = "halemu campaign /shared/ci.yaml --shard --out '/shared/ci/shards/{shard}'";
  const std::string s = slurm::ArrayScript(job);
  for (const char* line :
       {"#!/bin/bash\n", "#SBATCH --array=1-4\n", "#SBATCH --cpus-per-task=2\n",
        "#SBATCH --output=/shared/ci/slurm/task-%A_%a.out\n", "#SBATCH --partition=short\n",
        "#SBATCH --time=0:30:00\n", "#SBATCH --account=lab\n",
        "module load halemu\nexec halemu campaign /shared/ci.yaml --shard --out "
        "'/shared/ci/shards/{shard}'\n"}) {
    EXPECT_NE(s.find(line), std::string::npos) << line << " in\n" << s;
  }
  job.only_tasks = {2, 4};
  EXPECT_NE(slurm::ArrayScript(job).find("#SBATCH --array=2,4\n"), std::string::npos);
  job.merge_command = "halemu campaign merge --out /shared/ci";
  const std::string m = slurm::MergeScript(job);
  EXPECT_NE(m.find("exec halemu campaign merge --out /shared/ci\n"), std::string::npos) << m;
  EXPECT_EQ(m.find("--array"), std::string::npos) << m;
}

}  // namespace
}  // namespace halemu::emu::batch

namespace halemu::emu {
namespace {

namespace fs = std::filesystem;

// a shard's campaign.json as a task leaves it: rows of the given matrix indices, all passed
std::string ShardTable(const std::string& file, const std::vector<CampaignRun>& matrix,
                       const std::vector<int>& indices, const std::string& shard) {
  std::string rows;
  for (int i : indices) {
    const CampaignRun& r = matrix[static_cast<size_t>(i)];
    std::string faults;
    for (const auto& f : r.faults) faults += (faults.empty() ? "\"" : ", \"") + f + "\"";
    rows += std::string(rows.empty() ? "" : ",") + "\n{\"run\": \"" + r.id + "\", \"index\": " +
            std::to_string(i) + ", \"scenario\": \"" + r.scenario + "\", \"seed\": " +
            std::to_string(r.seed) + ", \"faults\": [" + faults + "], \"trigger\": \"" +
            r.trigger + "\", \"pass\": true, \"exit_code\": 0, \"failed\": \"\", " +
            "\"detection_latency_s\": 0.005, \"first_seen_latency_s\": 0.004, \"wall_s\": 1.5, " +
            "\"out\": \"runs/" + r.id + "\", \"command\": \"halemu run x\", \"not_judged\": \"\"}";
  }
  return "{\"name\": \"m\", \"campaign_file\": \"" + file + "\", \"shard\": \"" + shard +
         "\", \"matrix_runs\": " + std::to_string(matrix.size()) +
         ", \"interrupted\": false, \"rows\": [" + rows + "]}";
}

TEST(CampaignMerge, AMissingShardIsNamedAndItsRunsAreErrors) {
  const std::string d = fs::temp_directory_path().string() + "/halemu-merge-test-" +
                        std::to_string(getpid());
  fs::remove_all(d);
  fs::create_directories(d + "/s1");
  fs::create_directories(d + "/s2");  // started, never finished: no campaign.json
  const std::string file = d + "/m.yaml";
  std::ofstream(file) << "name: m\nscenarios: [" << HALEMU_WORLDS_DIR
                      << "/faults/seated.yaml]\nseeds: [1, 2]\nnominal: true\n"
                         "faults:\n  - {id: S2, target: knee_l, at_s: 1}\n";
  const std::vector<CampaignRun> matrix = ExpandCampaign(LoadCampaign(file));
  ASSERT_EQ(matrix.size(), 4U);
  // shard 1/2 holds indices 0 and 2
  std::ofstream(d + "/s1/campaign.json") << ShardTable(file, matrix, {0, 2}, "1/2");
  EXPECT_EQ(MergeCampaigns(d + "/merged", {d + "/s1", d + "/s2"}), 1);
  nlohmann::json j = nlohmann::json::parse(std::ifstream(d + "/merged/campaign.json"));
  EXPECT_EQ(j["pass"], false);
  EXPECT_EQ(j["completed"].get<int>(), 2);
  EXPECT_EQ(j["missing_runs"].get<int>(), 2);
  ASSERT_EQ(j["missing_shards"].size(), 1U);
  EXPECT_EQ(j["missing_shards"][0]["dir"].get<std::string>(), "../s2");
  EXPECT_NE(j["missing_shards"][0]["reason"].get<std::string>().find("no campaign.json"), std::string::npos);
  // the rows link their runs relative to the merged table
  EXPECT_EQ(j["rows"][0]["out"].get<std::string>(), "../s1/runs/r0000");
  // JUnit: two passing cases, the two runs of shard 2 as errors saying which shard
  std::ifstream in(d + "/merged/campaign.junit.xml");
  std::stringstream x;
  x << in.rdbuf();
  EXPECT_NE(x.str().find("tests=\"4\" failures=\"0\" errors=\"2\""), std::string::npos) << x.str();
  EXPECT_NE(x.str().find("not run: shard 2/2"), std::string::npos) << x.str();
  std::ifstream md(d + "/merged/report.md");
  std::stringstream m;
  m << md.rdbuf();
  EXPECT_NE(m.str().find("## Missing"), std::string::npos);
  // shard 2 was killed outright after one complete run (r0001), its manifest in place:
  // that run counts, from its summary; r0003 stays missing
  std::ofstream(d + "/s2/batch.json")
      << "{\"runs\": [\"r0001\", \"r0003\"], \"commands\": {\"r0001\": \"halemu run y\"}}";
  fs::create_directories(d + "/s2/runs/r0001");
  fs::create_directories(d + "/s2/runs/r0003");
  std::ofstream(d + "/s2/runs/r0001/summary.json")
      << "{\"pass\": true, \"interrupted\": false, \"wall_time_s\": 2.5, \"verdicts\": [], "
         "\"failures\": [], \"faults\": [{\"detection_latency_s\": 0.007}]}";
  std::ofstream(d + "/s2/runs/r0003/summary.json") << "{\"pass\": true, \"interrupted\": true}";
  EXPECT_EQ(MergeCampaigns(d + "/merged", {d + "/s1", d + "/s2"}), 1);
  nlohmann::json k = nlohmann::json::parse(std::ifstream(d + "/merged/campaign.json"));
  EXPECT_EQ(k["completed"].get<int>(), 3);
  EXPECT_EQ(k["missing_runs"].get<int>(), 1);
  ASSERT_EQ(k["rows"].size(), 3U);
  nlohmann::json r1 = k["rows"][1];
  EXPECT_EQ(r1["run"].get<std::string>(), "r0001");
  EXPECT_EQ(r1["pass"], true);
  EXPECT_EQ(r1["command"].get<std::string>(), "halemu run y");
  EXPECT_EQ(r1["out"].get<std::string>(), "../s2/runs/r0001");
  EXPECT_DOUBLE_EQ(r1["detection_latency_s"].get<double>(), 0.007);
  fs::remove_all(d);
}

}  // namespace
}  // namespace halemu::emu
