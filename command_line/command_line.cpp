#include "command_line.hpp"

#include <algorithm>
#include <memory>
#include <sstream>
#include <vector>

namespace dilatancy::command_line {

namespace {

constexpr std::size_t kNameColumn = 28;  // where descriptions start
constexpr std::size_t kTextWidth = 64;   // wrapped description width: lines of at most 92

// Words refilled to `width` columns; the text's own line breaks are kept (paragraphs, lists).
std::string wrap(const std::string& text, std::size_t width) {
  std::string out, line;
  std::istringstream lines(text);
  std::string source_line;
  bool first_line = true;
  while (std::getline(lines, source_line)) {
    if (!first_line) out += '\n';
    first_line = false;
    // Leading spaces of a source line are kept: they indent a list inside a description.
    const std::size_t indent = source_line.find_first_not_of(' ');
    const std::string lead = source_line.substr(0, indent == std::string::npos ? 0 : indent);
    std::istringstream words(source_line);
    std::string word;
    line = lead;
    while (words >> word) {
      if (line.size() > lead.size() && line.size() + 1 + word.size() > width) {
        out += line + '\n';
        line = lead;
      }
      line += (line.size() > lead.size() ? " " : "") + word;
    }
    out += line;
  }
  return out;
}

// CLI11's format with the house conventions: a flag appears under its short names and its
// first long name only (dilatancy-run's '_' spellings are stated once, not on every line), its
// description wrapped; the synopsis, when given, replaces CLI11's one-line "Usage:".
class HelpFormatter : public CLI::Formatter {
 public:
  explicit HelpFormatter(std::string usage) : usage_(std::move(usage)) { column_width(kNameColumn); }

  std::string make_option_name(const CLI::Option* opt, bool is_positional) const override {
    if (is_positional) return opt->get_name(true, false);
    std::string names;
    for (const std::string& s : opt->get_snames()) names += "-" + s + ",";
    const auto& long_names = opt->get_lnames();
    if (!long_names.empty()) return names + "--" + long_names.front();
    if (!names.empty()) names.pop_back();
    return names;
  }

  std::string make_option_desc(const CLI::Option* opt) const override {
    return wrap(opt->get_description(), kTextWidth);
  }

  std::string make_usage(const CLI::App* app, std::string name) const override {
    if (usage_.empty()) return CLI::Formatter::make_usage(app, std::move(name));
    return "Usage: " + usage_ + "\n";
  }

  std::string make_description(const CLI::App* app) const override {
    const std::string text = app->get_description();
    return text.empty() ? "" : wrap(text, kNameColumn + kTextWidth) + "\n\n";
  }

  std::string make_subcommand(const CLI::App* sub) const override {
    std::stringstream out;
    CLI::detail::format_help(out, sub->get_display_name(true), wrap(sub->get_description(), kTextWidth), kNameColumn);
    return out.str();
  }

  std::string make_footer(const CLI::App* app) const override {
    const std::string text = app->get_footer();
    return text.empty() ? "" : wrap(text, kNameColumn + kTextWidth) + "\n";
  }

  // CLI11 puts two blank lines between option groups; one is enough.
  std::string make_help(const CLI::App* app, std::string name, CLI::AppFormatMode mode) const override {
    std::string text = CLI::Formatter::make_help(app, std::move(name), mode);
    for (auto at = text.find("\n\n\n"); at != std::string::npos; at = text.find("\n\n\n", at)) text.erase(at, 1);
    return text;
  }

 private:
  std::string usage_;  // lines after the first are indented by the caller
};

// The option called `name` ("--quiet", without any "=value") in `app` or any of its commands.
const CLI::Option* find_option(const CLI::App& app, const std::string& name) {
  for (const CLI::Option* opt : app.get_options())
    if (!opt->get_positional() && opt->check_name(name)) return opt;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    if (const CLI::Option* opt = find_option(*sub, name)) return opt;
  return nullptr;
}

bool takes_value(const CLI::Option& opt) { return opt.get_expected_max() > 0; }

// argv[1...] in the reversed order CLI11 reads, with `--flag=` split into `--flag ""`. A
// `--toggle=X` is left out and named in `fault`, to be reported unless the line is answered.
// Nothing after "--" (positional arguments only) is touched.
std::vector<std::string> prepared_arguments(const CLI::App& app, int argc, const char* const* argv,
                                            std::string& fault) {
  std::vector<std::string> args;
  bool positional_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") positional_only = true;
    const auto eq = arg.find('=');
    if (positional_only || arg.rfind("--", 0) != 0 || eq == std::string::npos) {
      args.push_back(arg);
      continue;
    }
    const std::string name = arg.substr(0, eq);
    const CLI::Option* opt = find_option(app, name);
    if (opt && !takes_value(*opt)) {
      if (fault.empty()) fault = opt->get_name() + ": takes no value";
    } else if (opt && eq + 1 == arg.size()) {
      args.push_back(name);
      args.emplace_back();
    } else {
      args.push_back(arg);
    }
  }
  std::reverse(args.begin(), args.end());
  return args;
}

// The app and the commands selected on the line, outermost first.
std::vector<const CLI::App*> selected_chain(const CLI::App& app) {
  std::vector<const CLI::App*> chain{&app};
  for (std::size_t i = 0; i < chain.size(); ++i)
    for (const CLI::App* sub : chain[i]->get_subcommands()) chain.push_back(sub);
  return chain;
}

// The first flag given more than once, in declaration order; lists (TakeAll) excepted.
void refuse_repeats(const CLI::App& app) {
  for (const CLI::App* command : selected_chain(app))
    for (const CLI::Option* opt : command->get_options())
      if (opt->count() > 1 && opt->get_multi_option_policy() != CLI::MultiOptionPolicy::TakeAll)
        throw UsageError(opt->get_name() + ": given more than once");
}

std::string command_names(const CLI::App& app, const char* last_separator) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    if (!sub->get_name().empty() && !sub->get_group().empty()) names.push_back(sub->get_name());  // listed ones
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i)
    out += (i == 0 ? "" : i + 1 == names.size() ? last_separator : ", ") + names[i];
  return out;
}

// What is left over on the line, named: an unknown flag, an unknown command, a stray argument.
std::string describe_leftover(const CLI::App& app) {
  const std::vector<std::string> left = app.remaining(true);
  if (left.empty()) return "unexpected arguments; see --help";
  const std::string& first = left.front();
  if (first.size() > 1 && first[0] == '-') return "unknown flag " + first.substr(0, first.find('=')) + "; see --help";
  if (app.get_require_subcommand_min() > 0 && app.get_subcommands().empty())
    return "unknown command '" + first + "'; known: " + command_names(app, ", ");
  return "unexpected argument '" + first + "'; see --help";
}

// The first required flag or argument that is missing, or the missing command.
std::string describe_missing(const CLI::App& app) {
  if (app.get_require_subcommand_min() > 0 && app.get_subcommands().empty())
    return "a command is required: " + command_names(app, " or ") + "; see --help";
  for (const CLI::App* command : selected_chain(app))
    for (const CLI::Option* opt : command->get_options())
      if (opt->get_required() && opt->count() == 0) return opt->get_name() + ": required; see --help";
  return "";
}

// A CLI11 parse error in the house wording, naming the flag, argument or command at fault.
std::string describe(const CLI::App& app, const CLI::ParseError& e) {
  const std::string what = e.what();
  if (dynamic_cast<const CLI::ExtrasError*>(&e)) return describe_leftover(app);
  if (dynamic_cast<const CLI::RequiredError*>(&e)) {
    // CLI11 checks requirements before leftovers; a misspelt flag is the likelier cause.
    if (!app.remaining(true).empty()) return describe_leftover(app);
    const std::string missing = describe_missing(app);
    return missing.empty() ? what : missing;
  }
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e)) {
    // CLI11 names the option first: "--pressure: 1 required TEXT missing".
    const std::string name = what.substr(0, what.find(':'));
    for (const CLI::App* command : selected_chain(app))
      for (const CLI::Option* opt : command->get_options())
        if (opt->get_name() == name && opt->count() == 0) return name + ": needs a value";
  }
  return what;  // a check's own message, already "--flag: must be ..."
}

}  // namespace

void configure(CLI::App& app, const std::string& usage) {
  app.set_help_flag("-h,--help", "this text");
  // Repeats are kept for refuse_repeats to name (CLI11 would take a repeated toggle silently
  // and word a repeated value its own way); toggles take no value.
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast)->disable_flag_override();
  set_usage(app, usage);
}

void set_usage(CLI::App& app, const std::string& usage) { app.formatter(std::make_shared<HelpFormatter>(usage)); }

Parsed parse(CLI::App& app, int argc, const char* const* argv, std::initializer_list<const CLI::Option*> answering) {
  std::string fault;
  std::vector<std::string> args = prepared_arguments(app, argc, argv, fault);
  std::string failure;
  try {
    app.parse(args);
  } catch (const CLI::CallForHelp&) {
  } catch (const CLI::CallForAllHelp&) {
  } catch (const CLI::ParseError& e) {
    failure = describe(app, e);
  }
  Parsed parsed;
  for (const CLI::App* command : selected_chain(app)) {
    const CLI::Option* help = command->get_help_ptr();
    parsed.help = parsed.help || (help && help->count() > 0);
  }
  parsed.answered = parsed.help;
  for (const CLI::Option* flag : answering) parsed.answered = parsed.answered || flag->count() > 0;
  if (parsed.help) parsed.help_text = app.help();
  if (parsed.answered) return parsed;
  refuse_repeats(app);
  if (!fault.empty()) throw UsageError(fault);
  if (!failure.empty()) throw UsageError(failure);
  return parsed;
}

std::string both_spellings(const std::string& name) {
  std::string other = name;
  const bool dashed = name.find('-') != std::string::npos;
  std::replace(other.begin(), other.end(), dashed ? '-' : '_', dashed ? '_' : '-');
  return "--" + name + (other == name ? "" : ",--" + other);
}

}  // namespace dilatancy::command_line
