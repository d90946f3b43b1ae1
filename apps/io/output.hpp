// Outputs that are all-or-nothing. A command collects its output files in one OutputTransaction;
// commit() runs every writer into a temporary file beside its target and, only when all of them
// have succeeded, renames them onto their targets. On any failure, and on SIGINT, SIGTERM,
// SIGHUP, SIGPIPE or SIGXFSZ, every temporary file is removed and no target is changed.
//
// Targets:
//  * a regular file or a new name: written through a temporary file created with O_EXCL |
//    O_NOFOLLOW, mode 0666 & ~umask (an existing file's mode is kept), in the target's own
//    directory, under a name no other process can predict (".NAME.<16 random hex digits>.tmp");
//  * a symbolic link: written through. The link is resolved (also a dangling one) and the file
//    it names is replaced; the link stays;
//  * "-": standard output, written directly when its turn comes;
//  * an existing character device or FIFO (/dev/null, /dev/stdout, a named pipe): written
//    directly, opened without O_CREAT or O_TRUNC, never replaced. Such a target cannot be taken
//    back: what a writer has sent to it stays sent when a later output fails;
//  * anything else (a directory, a block device, a socket) is refused.
// Every failure throws InputError "PATH: what (reason)". SIGKILL cannot be caught: after it a
// hidden ".NAME.*.tmp" file may remain.
//
// The renames are a journal (issue 21): an existing target is exchanged with its temporary file
// (renameat2 RENAME_EXCHANGE, so the old file lives on under the temporary name until the last
// rename succeeded; a hard link keeps it on a filesystem without the exchange), a new one is
// created with RENAME_NOREPLACE. When the k-th rename is refused (an immutable or foreign file,
// a target that became a directory), the k − 1 before it are taken back in reverse order and the
// message names the file: "b.csv: cannot replace the file (Operation not permitted); no output
// was written". Only on a filesystem with neither exchange nor hard links is a replaced file
// replaced for good.
//
// An output that is one of the command's inputs (the same file by device and inode, whatever
// the path or link that names it) is refused before anything runs (check_output_paths,
// check_output_directory with `inputs`) and again at commit (forbid_inputs).
#pragma once

#include <functional>
#include <initializer_list>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace sinsalign::io {

/// Writes one output into the stream it is given; throws to abandon the transaction.
using OutputWriter = std::function<void(std::ostream&)>;

class OutputTransaction {
  public:
    OutputTransaction();
    /// Without commit(): removes every temporary file and every directory add_directory() made.
    ~OutputTransaction();
    OutputTransaction(const OutputTransaction&) = delete;
    OutputTransaction& operator=(const OutputTransaction&) = delete;

    /// Adds an output: `writer` runs at commit(), after the writers added before it (so one may
    /// use what an earlier one computed). Checks the path now and throws InputError if it can
    /// never be written (missing directory, a directory, a path already added, ...); a path
    /// inside a directory given before to add_directory() is checked at commit(), once it exists.
    void add(const std::string& path, OutputWriter writer);
    /// An output written while the command runs (a campaign's per-run CSV, issue 21 F4): its
    /// temporary file is made now (and the directories of add_directory() before it), the
    /// stream returned is written until commit(), which flushes and checks it and renames it
    /// with the others; without commit() it is removed like the rest. Standard output ("-")
    /// receives the bytes at commit(), in the order the outputs were added. The stream is valid
    /// until the transaction ends. Throws InputError as add() does.
    std::ostream& add_stream(const std::string& path);
    /// A directory (with its parents) made at commit() before any file; removed again by a
    /// failing commit() if it did not exist. Throws InputError now if it cannot be made.
    void add_directory(const std::string& dir);
    /// Runs after a successful commit(), in order (a plot tool reading the files). What it
    /// throws propagates from commit(); the files stay.
    void after_commit(std::function<void()> action);
    /// The command's inputs: an output that is one of them (the same file by device and inode,
    /// through any symbolic link or other name) is refused by add() and again at commit().
    void forbid_inputs(const std::vector<std::string>& inputs);

    /// Runs the writers, then renames every temporary file onto its target (with the signals
    /// above blocked, so that a signal never leaves half of the targets renamed). On failure
    /// removes every temporary file and made directory, and throws InputError (or what the
    /// writer threw). At most one commit() per transaction.
    void commit();

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Writes `path` through `writer`: a transaction of one output (see OutputTransaction).
void write_file_atomically(const std::string& path, const OutputWriter& writer);

/// Refuses, before any work is done, the output paths of a command that could never be written:
/// a missing directory, a directory, a block device or socket, an unwritable directory, a path
/// given twice, a path that is one of the command's `inputs` (the same file by device and
/// inode: "s.toml: is the input s.toml; an output never replaces an input"). "" and "-" pass,
/// as outputs and as inputs. Throws InputError naming the path.
void check_output_paths(std::initializer_list<const std::string*> paths,
                        const std::vector<std::string>& inputs);

/// Refuses, before any work is done, a directory that could not be made: it exists and is not
/// a directory, or its nearest existing ancestor is not a writable directory ("" passes); and,
/// when it exists, a file `names` in it that is one of the `inputs` (a --plot DIR whose
/// history.csv is the --data log).
void check_output_directory(const std::string& dir, const std::vector<std::string>& names = {},
                            const std::vector<std::string>& inputs = {});

/// Throws InputError when `output` (which may not exist) is the same file as one of `inputs`.
void refuse_output_onto_input(const std::string& output, const std::vector<std::string>& inputs);

/// Creates a directory (and parents) now. Throws InputError naming it on failure.
void make_directory(const std::string& dir);

/// The `--plot DIR` of every command, added to `out`: DIR is made, DIR/<csv_name> and
/// DIR/<json_name> become outputs of the transaction, and after the commit tools/<script> runs
/// on CSV JSON DIR.
void plot_with_tool(OutputTransaction& out, const std::string& script, const std::string& dir,
                    const std::string& csv_name, const OutputWriter& csv,
                    const std::string& json_name, const OutputWriter& json);

/// Runs `/usr/bin/python3 tools/<script> args...` (tools/ = $SINSALIGN_TOOLS or the source
/// tree's) as an argument vector through posix_spawn: no shell ever sees the arguments. An
/// argument that starts with '-' is passed as "./-...". Throws InputError with the tool's exit
/// status when it fails (matplotlib missing, say).
void run_plot_tool(const std::string& script, const std::vector<std::string>& args,
                   const std::vector<std::string>& options = {});

}  // namespace sinsalign::io
