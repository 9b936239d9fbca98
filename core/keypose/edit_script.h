// Edit scripts: the text `keypose-cli edit --script` reads, one edit per line (docs/library.md,
// "Edits"; grammar in docs/formats.md, "Edit scripts").
//
//   line   = [ws] [command [ws]] ["#" comment]      (blank and comment-only lines do nothing)
//   command = clip ws action
//   clip   = bare | quoted
//   bare   = one or more bytes other than space, tab and '"', not starting with '#'
//   quoted = '"' { byte other than '"' and '\' | '\"' | '\\' } '"'
//   action = "+" digits | "-" digits | "reset"      (digits: 0–2147483647)
//
// A trailing "\r" (CRLF files) is ignored. Errors are ParseError "name:line:column: error:
// expected …, got '…'" with a short escaped excerpt of what was found.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace keypose {

struct EditCommand {
    enum class Op { Add, Remove, Reset };
    std::string clip; // as written, quotes and escapes removed
    Op op = Op::Reset;
    int frame = 0; // Add/Remove only
    int line = 0; // 1-based line in the script

    bool operator==(const EditCommand&) const = default;
};

// One line (without its "\n"); nullopt for a blank or comment-only line. `name` and
// `lineNumber` are used in errors. Malformed: ParseError.
std::optional<EditCommand> parseEditScriptLine(
    std::string_view line, const std::string& name, int lineNumber);
// A whole script ("\n"-separated lines); stops at the first malformed line (ParseError).
std::vector<EditCommand> parseEditScript(std::string_view text, const std::string& name);

} // namespace keypose
