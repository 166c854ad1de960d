#include "cli/mpi_scoring.h"

#include "cli/count_wire.h"
#include "cli/chunk_log.h"

#include <CLI/CLI.hpp>
#include <mpi.h>

#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <deque>

namespace vantage::cli {

namespace {

constexpr int kResultsTag = 1;  // rank → 0: the results of a chunk (or none: ready for work)
constexpr int kWorkTag = 2;     // 0 → rank: a chunk of poses
constexpr int kStopTag = 3;     // 0 → rank: nothing left
constexpr std::size_t kChunkPoses = kScoreChunkPoses;
// Chunks sent ahead to each rank: enough that a rank still has work while rank 0 scores a chunk of its own
// (rank 0 answers only between its chunks).
constexpr int kChunksInFlight = 4;

// mpirun ends the whole job when a rank dies (killed, crashed): the others get SIGTERM. Rank 0, which alone
// writes output and has not written any yet, says so on one line instead of vanishing silently (with mpirun -q
// that line is the job's only message; without, mpirun's own banner names the rank that died).
extern "C" void stopped_by_mpirun(int signal) {
  static const char message[] =
      "vantage: error: rank 0: the MPI job was stopped before every pose was scored (a rank failed or was killed); "
      "no output was written (--resume goes on from the chunks finished so far)\n";
  [[maybe_unused]] const ssize_t written = ::write(2, message, sizeof message - 1);
  ::_exit(128 + signal);
}

int this_rank = 0;

// An MPI call that failed: a rank died under it. Open MPI's default would abort without a word.
void check(int code) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, text, &length);
  std::fprintf(stderr,
               "vantage: error: rank %d: the MPI job lost a rank before every pose was scored (%.*s); no output was "
               "written (--resume goes on from the chunks finished so far)\n",
               this_rank, length, text);
  std::fflush(stderr);
  ::_exit(1);
}

class MpiSession {
 public:
  MpiSession() {
    MPI_Init(nullptr, nullptr);
    // Failures come back as codes (check() above) instead of aborting the process.
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  }
  ~MpiSession() { MPI_Finalize(); }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

// The wire form of a chunk of poses (counts: cli/count_wire.h).
std::string encode_poses(std::uint64_t chunk, const std::vector<Pose>& poses, std::size_t first, std::size_t count) {
  std::string out;
  put_bytes(out, chunk);
  put_bytes(out, std::uint64_t(count));
  for (std::size_t k = first; k < first + count; ++k)
    for (int i = 0; i < 16; ++i) put_bytes(out, poses[k].matrix().data()[i]);
  return out;
}

std::string receive(int source, int tag, MPI_Status* status) {
  MPI_Status probe;
  check(MPI_Probe(source, tag, MPI_COMM_WORLD, &probe));
  int size = 0;
  MPI_Get_count(&probe, MPI_BYTE, &size);
  std::string bytes(static_cast<std::size_t>(size), '\0');
  check(MPI_Recv(bytes.data(), size, MPI_BYTE, probe.MPI_SOURCE, probe.MPI_TAG, MPI_COMM_WORLD, status));
  return bytes;
}

// A counted scoring of poses: a pose the engine cannot score keeps its status with zero counts (the contract).
std::vector<ViewCounts> score(RankScorer& scorer, std::span<const Pose> poses) {
  std::vector<ViewCounts> counts = scorer.evaluator->evaluate(scorer.camera, poses, scorer.options);
  for (ViewCounts& c : counts)
    if (c.status != PoseStatus::ok) {
      ViewCounts zero;
      zero.status = c.status;
      c = zero;
    }
  return counts;
}

// Every rank's setup outcome: "" for success, else its message; rank 0 learns all of them.
std::vector<std::string> gather_setup_errors(const std::string& mine, int rank, int ranks) {
  const int length = int(mine.size());
  std::vector<int> lengths(std::size_t(ranks), 0), offsets(std::size_t(ranks), 0);
  MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  int total = 0;
  for (int r = 0; r < ranks; ++r) {
    offsets[std::size_t(r)] = total;
    total += lengths[std::size_t(r)];
  }
  std::string all(std::size_t(std::max(total, 1)), '\0');
  MPI_Gatherv(mine.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
  std::vector<std::string> errors(static_cast<std::size_t>(ranks));
  if (rank == 0)
    for (int r = 0; r < ranks; ++r) errors[std::size_t(r)] = all.substr(std::size_t(offsets[std::size_t(r)]), std::size_t(lengths[std::size_t(r)]));
  return errors;
}

}  // namespace

std::optional<std::vector<ViewCounts>> score_across_ranks(
    const std::function<RankScorer()>& setup, const std::function<std::vector<Pose>()>& load_poses,
    const std::function<std::unique_ptr<ChunkLog>(std::size_t poses)>& open_log, std::unique_ptr<ChunkLog>& log,
    MpiTraffic* traffic) {
  MpiSession session;
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  this_rank = rank;
  if (rank == 0) {  // from the start: a rank may die while the others still load the world
    std::signal(SIGTERM, stopped_by_mpirun);
    std::signal(SIGABRT, stopped_by_mpirun);  // an MPI layer that aborts on a dead peer
  }

  RankScorer scorer;
  std::vector<Pose> poses;
  std::string failure;
  try {
    scorer = setup();
    if (rank == 0) {
      poses = load_poses();
      log = open_log(poses.size());
    }
  } catch (const std::exception& error) {
    failure = error.what();
    if (failure.empty()) failure = "setup failed";
  }
  // Everyone hears of any failure before any work starts, so no rank is left waiting for the others.
  const std::vector<std::string> errors = gather_setup_errors(failure, rank, ranks);
  int failed = failure.empty() ? 0 : 1, any_failed = 0;
  MPI_Allreduce(&failed, &any_failed, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  if (any_failed) {
    // Every rank leaves with status 2. mpirun stops the job as soon as one has, so rank 0 says why at once, and
    // from then on its SIGTERM means nothing new.
    if (rank == 0) {
      std::signal(SIGTERM, SIG_IGN);
      for (int r = 0; r < ranks; ++r)
        if (!errors[std::size_t(r)].empty()) {
          // The rank's own message already says file, field and value (bad input: status 2, as without MPI).
          std::fprintf(stderr, "vantage: error: rank %d: %s\n", r, errors[std::size_t(r)].c_str());
          std::fflush(stderr);
          break;
        }
    }
    throw CLI::RuntimeError("", 2);
  }

  if (rank != 0) {
    // Say ready, then score each chunk as it comes and send its results, until rank 0 says stop. Rank 0 keeps
    // kChunksInFlight chunks in flight per rank, so the next one is already here while this one is scored: a
    // rank does not wait for rank 0 to finish a chunk of its own before it gets work.
    // Results go back without waiting too: a chunk's counts (~4.5 KB) are above the eager limit, and a blocking
    // send would hold this rank until rank 0 had finished a chunk of its own and posted the receive.
    std::deque<std::pair<MPI_Request, std::string>> replies;
    const auto reply = [&](std::string bytes) {
      replies.emplace_back(MPI_REQUEST_NULL, std::move(bytes));
      std::string& message = replies.back().second;
      MPI_Isend(message.data(), int(message.size()), MPI_BYTE, 0, kResultsTag, MPI_COMM_WORLD, &replies.back().first);
      for (int sent = 1; sent && !replies.empty();) {  // forget the sends that have completed, oldest first
        MPI_Test(&replies.front().first, &sent, MPI_STATUS_IGNORE);
        if (sent) replies.pop_front();
      }
    };
    reply(encode_counts(~std::uint64_t(0), {}));
    for (;;) {
      MPI_Status status;
      MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
      if (status.MPI_TAG == kStopTag) {
        MPI_Recv(nullptr, 0, MPI_BYTE, 0, kStopTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        for (auto& [request, bytes] : replies) MPI_Wait(&request, MPI_STATUS_IGNORE);
        return std::nullopt;
      }
      const std::string work = receive(0, kWorkTag, &status);
      std::size_t at = 0;
      const auto chunk = take_value<std::uint64_t>(work, at);
      std::vector<Pose> batch(take_value<std::uint64_t>(work, at));
      for (Pose& pose : batch)
        for (int i = 0; i < 16; ++i) pose.matrix().data()[i] = take_value<double>(work, at);
      reply(encode_counts(chunk, score(scorer, batch)));
    }
  }

  // Rank 0: chunks handed out on demand, and scored here while nobody is waiting for one.
  const std::size_t chunks = (poses.size() + kChunkPoses - 1) / kChunkPoses;
  std::vector<std::vector<ViewCounts>> results(chunks);
  // The chunks still to score, in order: those a resumed log already holds are taken from it.
  std::vector<std::size_t> pending;
  for (std::size_t c = 0; c < chunks; ++c) {
    if (log)
      if (const auto kept = log->finished().find(c); kept != log->finished().end()) {
        results[c] = kept->second;
        continue;
      }
    pending.push_back(c);
  }
  const auto span_of = [&](std::size_t c) {
    const std::size_t first = c * kChunkPoses;
    return std::span<const Pose>(poses).subspan(first, std::min(kChunkPoses, poses.size() - first));
  };
  const auto finish = [&](std::size_t c, std::vector<ViewCounts> counts) {
    if (log) log->append(c, counts);
    results[c] = std::move(counts);
  };
  std::size_t next = 0, done = 0;  // into pending
  int active = ranks - 1;
  MpiTraffic counted;
  counted.ranks = ranks;
  counted.chunks = chunks;
  // Rank 0 scores a chunk itself first, so that its backend has built what it describes (the JSON output names
  // it) whatever the other ranks take, even when a resumed log holds every chunk.
  if (chunks > 0) {
    if (pending.empty()) {
      score(scorer, span_of(0));
    } else {
      finish(pending[next], score(scorer, span_of(pending[next])));
      ++next;
      ++done;
      ++counted.chunks_here;
    }
  }
  std::vector<int> in_flight(std::size_t(ranks), 0);  // chunks sent to each rank and not yet back
  // Work goes out without waiting: a chunk (~8 KB) is above shared memory's eager limit, so a blocking send would
  // hold rank 0 until the rank had finished its current chunk. Each buffer lives until its send completes.
  std::deque<std::pair<MPI_Request, std::string>> sending;
  const auto send_next = [&](int to) {
    const std::size_t c = pending[next++];
    const std::size_t first = c * kChunkPoses, count = std::min(kChunkPoses, poses.size() - first);
    sending.emplace_back(MPI_REQUEST_NULL, encode_poses(c, poses, first, count));
    std::string& work = sending.back().second;
    counted.bytes_to_ranks += work.size();
    counted.poses_to_ranks += count;
    check(MPI_Isend(work.data(), int(work.size()), MPI_BYTE, to, kWorkTag, MPI_COMM_WORLD, &sending.back().first));
    ++in_flight[std::size_t(to)];
    for (int sent = 1; sent && !sending.empty();) {  // forget the sends that have completed, oldest first
      check(MPI_Test(&sending.front().first, &sent, MPI_STATUS_IGNORE));
      if (sent) sending.pop_front();
    }
  };
  while (done < pending.size() || active > 0) {
    int waiting = 0;
    MPI_Status status;
    check(MPI_Iprobe(MPI_ANY_SOURCE, kResultsTag, MPI_COMM_WORLD, &waiting, &status));
    if (!waiting && next < pending.size()) {
      const std::size_t c = pending[next++];
      finish(c, score(scorer, span_of(c)));
      ++done;
      ++counted.chunks_here;
      continue;
    }
    const std::string message = receive(MPI_ANY_SOURCE, kResultsTag, &status);
    const int from = status.MPI_SOURCE;
    counted.bytes_from_ranks += message.size();
    std::uint64_t chunk = 0;
    std::vector<ViewCounts> counts = decode_counts(message, chunk);
    const bool first_contact = chunk == ~std::uint64_t(0);
    if (!first_contact) {
      finish(chunk, std::move(counts));
      ++done;
      --in_flight[std::size_t(from)];
    }
    for (int k = 0; k < (first_contact ? kChunksInFlight : 1) && next < pending.size(); ++k) send_next(from);
    if (in_flight[std::size_t(from)] == 0) {
      check(MPI_Send(nullptr, 0, MPI_BYTE, from, kStopTag, MPI_COMM_WORLD));
      --active;
    }
  }
  for (auto& [request, bytes] : sending) check(MPI_Wait(&request, MPI_STATUS_IGNORE));
  std::vector<ViewCounts> all;
  all.reserve(poses.size());
  for (auto& chunk : results)
    for (auto& c : chunk) all.push_back(std::move(c));
  std::signal(SIGTERM, SIG_DFL);
  std::signal(SIGABRT, SIG_DFL);
  counted.backend_description = scorer.evaluator->description();
  if (traffic) *traffic = counted;
  return all;
}

}  // namespace vantage::cli
