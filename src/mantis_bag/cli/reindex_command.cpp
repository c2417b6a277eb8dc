#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "mantis_bag/bag_reader.hpp"

namespace mantis_bag::cli
{

void register_reindex(CLI::App & app, ExitCode & exit_code)
{
  auto uri = std::make_shared<std::string>();
  CLI::App * sub = app.add_subcommand("reindex",
      "Rebuild the summary, footer and metadata.yaml of a bag whose writer was killed: every "
      "complete chunk and complete unchunked message is kept, the damaged tail is dropped, and "
      "each .mcap file is rewritten (same compression) through a temporary file.");
  sub->add_option("dir", *uri, "bag directory")->required()->check(CLI::ExistingDirectory);
  sub->callback([uri, &exit_code] {
      try {
        std::cerr << "reindexing " << *uri << " ...\n";
        ReindexResult r = reindex_bag(*uri, [](const std::string & line) {
            std::cerr << line << "\n";
          });
        for (const auto & f : r.files) {
          std::cout << f.path.filename().string() << ": kept " << f.messages_kept
                    << " messages in " << f.chunks_kept << " chunks";
          if (f.bytes_dropped > 0) {std::cout << ", dropped " << f.bytes_dropped << " bytes";}
          if (!f.stop_reason.empty()) {std::cout << " (" << f.stop_reason << ")";}
          std::cout << "\n";
        }
        std::cout << "metadata.yaml: " << r.metadata.message_count << " messages, "
                  << r.metadata.topics_with_message_count.size() << " topics, "
                  << r.metadata.files.size() << " files\n";
        exit_code.value = 0;
      } catch (const std::exception & e) {
        std::cerr << "mantis-bag reindex: " << e.what() << "\n";
        exit_code.value = 2;
      }
    });
}

}  // namespace mantis_bag::cli
