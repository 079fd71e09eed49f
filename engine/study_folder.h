// The recordings of a data folder, seen as a lab keeps track of a study: who has been run on
// which task, which sessions are unfinished, and how the finished ones balance the A/B orders.
// The setup screen reads it to warn before a participant ID is used twice, and `mimi sessions`
// prints it.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "engine/session_summary.h"

namespace mimi {

struct FolderSession {
  std::string path, task, order, device, started_at, ended_at;
  // finished | aborted | running (a session writes it now) | interrupted (it was running when
  // its process died: resumable)
  std::string state;
  int participant = 0;
  int episodes_planned = 0;  // the protocol's practice, phase A and at most phase B; 0 if unknown
  int notes = 0;             // the experimenter's
  // Its committed episodes (summary.episodes), its phases' rewards and MI so far, rho(MI, reward).
  SessionSummary summary;
  bool unfinished() const { return state != "finished"; }
};

// A .sqlite file of the folder that is not a readable recording (damaged, from a newer version).
struct UnreadableRecording {
  std::string path, error;
};

struct StudyFolder {
  std::string dir;
  std::string unusable;                 // data_folder_problem(dir)
  std::vector<FolderSession> sessions;  // newest first
  std::vector<UnreadableRecording> unreadable;
  // What each file looked like when read ("size:mtime" of the file and its WAL), so that a rescan
  // opens only the recordings that changed.
  std::map<std::string, std::string> stamps;
};

// Why no recording can go in dir, else "": it names a file (or a device), or it is missing and so
// is the folder it would be made in (only the last part of a data folder's path is made, so that a
// mistyped path does not grow a tree). Said after the path: "DIR: not a folder (...)".
std::string data_folder_problem(const std::string& dir);

// Reads every *.sqlite of dir (not its subfolders). A folder that does not exist is empty (it is
// created for the first recording).
// previous: an earlier scan of the same folder, whose unchanged files are not opened again (the
// setup screen rescans every few seconds, and a study's folder holds dozens of recordings).
StudyFolder scan_study_folder(const std::string& dir, const StudyFolder* previous = nullptr);

// The folder's sessions of one participant on one task, newest first.
std::vector<FolderSession> sessions_of(const StudyFolder& folder, const std::string& task,
                                       int participant);

// One past the highest participant ID with a session of the task in the folder (0 if none).
int next_free_participant(const StudyFolder& folder, const std::string& task);

// The finished sessions of a task by phase order ("AB", "BA"), for checking the counterbalancing.
std::map<std::string, int> finished_orders(const StudyFolder& folder, const std::string& task);

// The participant IDs with more than one session of the task in the folder, in increasing order.
std::vector<int> repeated_participants(const StudyFolder& folder, const std::string& task);

// The study's headline so far: the finished sessions of a task, with the mean over them of each
// session's phase-A true reward, phase-B last-50 true reward and rho(MI, reward); a figure no
// finished session has is NaN.
struct TaskResults {
  int sessions = 0;
  double a_true_reward = 0, b_last50_true_reward = 0, spearman_mi_true = 0;
};
TaskResults finished_results(const StudyFolder& folder, const std::string& task);

}  // namespace mimi
