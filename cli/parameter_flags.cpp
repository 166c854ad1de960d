#include "cli/parameter_flags.h"

#include "engine/assets.h"

#include <algorithm>

namespace vantage::cli {

std::string flag_of(const std::string& parameter) {
  std::string flag = "--" + parameter;
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag;
}

ParameterFlags::ParameterFlags(CLI::App& command, planners::ParameterSet& declared, std::string default_asset)
    : declared_(declared), default_asset_(std::move(default_asset)) {
  command.add_option("--parameters", file_, "Parameter file (.yaml; keys as the flags below, without --, nested at the dots)")
      ->default_str(default_asset_.empty() ? "" : default_asset_ + " of the assets");
  for (const planners::ParameterSet::Parameter& p : declared_.parameters()) {
    Given given{p.name, flag_of(p.name), nullptr, std::make_unique<std::string>()};
    // The rule carries the unit ("a number >= 0 (m)"); add it where the rule does not.
    std::string help = p.help + "; " + p.rule;
    if (!p.unit.empty() && p.rule.find("(" + p.unit + ")") == std::string::npos) help += " [" + p.unit + "]";
    // A bool is a flag (--keep-going, or --keep-going=false); everything else takes a value, as in the file.
    given.option = p.is_flag ? command.add_flag(given.flag, *given.text, help) : command.add_option(given.flag, *given.text, help);
    given.option->default_str(p.text());
    if (!p.is_flag) given.option->type_name("VALUE");
    flags_.push_back(std::move(given));
  }
}

std::string ParameterFlags::file() const {
  if (!file_.empty() || default_asset_.empty()) return file_;
  return asset_path(default_asset_).string();
}

void ParameterFlags::apply() {
  if (const std::string path = file(); !path.empty()) declared_.read_file(path);
  for (const Given& g : flags_)
    if (g.option->count() > 0) {
      const bool bare_flag = declared_.find(g.name)->is_flag && g.text->empty();
      declared_.set_text(g.name, bare_flag ? "true" : *g.text, g.flag);
    }
  declared_.check();
}

}  // namespace vantage::cli
