#include "core/wordnet_lookup.h"

#include <wn.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>

namespace xmogen::wordnet {

namespace {

// Everything below touches libwordnet's globals; one lock for all of it (see the header).
std::mutex& libraryMutex() {
  static std::mutex m;
  return m;
}

bool g_open = false;          // guarded by libraryMutex()
std::string g_first_message;  // guarded by libraryMutex(); first library message since cleared
std::map<long, NounSynset> g_synsets;  // guarded by libraryMutex()

// The library reports errors through this hook (default: print to stderr). Capturing them lets
// the error we throw say what the library saw instead of leaving a stray line on stderr.
int captureMessage(char* message) {
  std::string m = message ? message : "";
  while (!m.empty() && std::isspace(static_cast<unsigned char>(m.back()))) m.pop_back();
  // Keep the first message only: wninit reports the first missing data file and then one line
  // for every other file, and the first one explains the failure.
  if (g_first_message.empty()) g_first_message = m;
  return -1;
}

std::string searchDirLocked() {
  // The same precedence as the library's own wninit() (wnutil.c).
  if (const char* dir = std::getenv("WNSEARCHDIR")) return dir;
  if (const char* home = std::getenv("WNHOME")) return std::string(home) + "/dict";
  return "/usr/share/wordnet";  // Debian's compiled-in DEFAULTPATH
}

void ensureOpenLocked() {
  if (g_open) return;
  display_message = captureMessage;
  g_first_message.clear();
  if (wninit() != 0) {
    std::string msg = "WordNet dictionary files not found in '" + searchDirLocked() +
                      "' (install Debian's wordnet-base, or point WNSEARCHDIR at the folder "
                      "holding index.noun and data.noun)";
    if (!g_first_message.empty()) msg += ": " + g_first_message;
    throw WordNetUnavailable(msg);
  }
  g_open = true;
}

// libwordnet takes mutable char* and a bounded buffer; copy into one.
bool toBuffer(std::string_view s, char (&buf)[WORDBUF]) {
  if (s.empty() || s.size() >= WORDBUF) return false;
  s.copy(buf, s.size());
  buf[s.size()] = '\0';
  return true;
}

std::string stripParentheses(const char* defn) {
  std::string g = defn ? defn : "";
  while (!g.empty() && std::isspace(static_cast<unsigned char>(g.back()))) g.pop_back();
  if (g.size() >= 2 && g.front() == '(' && g.back() == ')') g = g.substr(1, g.size() - 2);
  return g;
}

// The synset offsets of every sense of `key` as `pos` (WordNet's order); the lock must be held.
std::vector<long> sensesLocked(const std::string& key, int pos) {
  char buf[WORDBUF];
  if (!toBuffer(key, buf)) return {};
  IndexPtr idx = index_lookup(buf, pos);
  if (!idx) return {};
  std::vector<long> offsets(idx->offset, idx->offset + idx->off_cnt);
  free_index(idx);
  return offsets;
}

// Appends the lower-cased words of the synset at `offset` that are not `skip` and not in `out`.
void appendSynsetWordsLocked(int pos, long offset, const std::string& skip,
                             std::vector<std::string>& out) {
  SynsetPtr s = read_synset(pos, offset, nullptr);
  if (!s) return;  // a dangling pointer in the data files: nothing to add
  for (int i = 0; i < s->wcount; ++i) {
    const std::string w = normaliseLemma(s->words[i]);
    if (w != skip && std::find(out.begin(), out.end(), w) == out.end()) out.push_back(w);
  }
  free_synset(s);
}

}  // namespace

const char* partOfSpeechName(PartOfSpeech pos) {
  switch (pos) {
    case PartOfSpeech::kNoun:
      return "noun";
    case PartOfSpeech::kVerb:
      return "verb";
    case PartOfSpeech::kAdjective:
      return "adjective";
    case PartOfSpeech::kAdverb:
      return "adverb";
  }
  return "?";
}

std::string NounSynset::senseKey() const {
  // lemma%ss_type:lex_filenum:lex_id:head_word:head_id, with ss_type 1 for nouns and the head
  // fields empty (they are only used by adjective satellites). Lemmas in sense keys are lower case.
  std::string lemma = words.empty() ? std::string() : words.front();
  for (char& c : lemma) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  char tail[32];
  std::snprintf(tail, sizeof tail, "%%1:%02d:%02d::", lex_file, first_lex_id);
  return lemma + tail;
}

std::string normaliseLemma(std::string_view word) {
  size_t b = 0, e = word.size();
  while (b < e && std::isspace(static_cast<unsigned char>(word[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(word[e - 1]))) --e;
  std::string out;
  out.reserve(e - b);
  for (size_t i = b; i < e; ++i) {
    const unsigned char c = static_cast<unsigned char>(word[i]);
    out += std::isspace(c) ? '_' : static_cast<char>(std::tolower(c));
  }
  return out;
}

std::vector<long> nounSenses(std::string_view lemma) {
  const std::string key = normaliseLemma(lemma);
  std::lock_guard<std::mutex> lock(libraryMutex());
  ensureOpenLocked();
  char buf[WORDBUF];
  if (!toBuffer(key, buf)) return {};
  IndexPtr idx = index_lookup(buf, NOUN);
  if (!idx) return {};
  std::vector<long> offsets;
  for (int i = 0; i < idx->off_cnt; ++i) offsets.push_back(static_cast<long>(idx->offset[i]));
  free_index(idx);
  return offsets;
}

NounSynset nounSynset(long offset) {
  std::lock_guard<std::mutex> lock(libraryMutex());
  ensureOpenLocked();
  if (auto it = g_synsets.find(offset); it != g_synsets.end()) return it->second;
  g_first_message.clear();
  SynsetPtr s = read_synset(NOUN, offset, nullptr);
  if (!s) {
    throw std::runtime_error("WordNet: no noun synset at offset " + std::to_string(offset) +
                             (g_first_message.empty() ? "" : " (" + g_first_message + ")"));
  }
  NounSynset out;
  out.offset = offset;
  out.lex_file = s->fnum;
  for (int i = 0; i < s->wcount; ++i) out.words.emplace_back(s->words[i]);
  out.first_lex_id = s->wcount > 0 ? s->lexid[0] : 0;
  out.gloss = stripParentheses(s->defn);
  for (int p = 0; p < s->ptrcount; ++p) {
    // Instance hypernyms (@i) count too: they are how proper-noun synsets join the tree.
    if ((s->ptrtyp[p] == HYPERPTR || s->ptrtyp[p] == INSTANCE) && s->ppos[p] == NOUN)
      out.hypernyms.push_back(s->ptroff[p]);
  }
  free_synset(s);
  g_synsets.emplace(offset, out);
  return out;
}

std::vector<std::string> baseForms(std::string_view word, PartOfSpeech pos) {
  const std::string key = normaliseLemma(word);
  std::lock_guard<std::mutex> lock(libraryMutex());
  ensureOpenLocked();
  char buf[WORDBUF];
  if (!toBuffer(key, buf)) return {};
  std::vector<std::string> out;
  // morphstr works like strtok: the first call takes the word, later calls NULL, until NULL.
  for (char* m = morphstr(buf, static_cast<int>(pos)); m;
       m = morphstr(nullptr, static_cast<int>(pos))) {
    if (key != m) out.emplace_back(m);
  }
  return out;
}

std::vector<PartOfSpeech> partsOfSpeech(std::string_view word) {
  const std::string key = normaliseLemma(word);
  std::lock_guard<std::mutex> lock(libraryMutex());
  ensureOpenLocked();
  std::vector<PartOfSpeech> out;
  char buf[WORDBUF];
  if (!toBuffer(key, buf)) return out;
  for (PartOfSpeech pos : {PartOfSpeech::kNoun, PartOfSpeech::kVerb, PartOfSpeech::kAdjective,
                           PartOfSpeech::kAdverb}) {
    toBuffer(key, buf);  // index_lookup may not modify it, but the C API does not promise that
    if (IndexPtr idx = index_lookup(buf, static_cast<int>(pos))) {
      out.push_back(pos);
      free_index(idx);
    }
  }
  return out;
}

int senseCount(std::string_view lemma, PartOfSpeech pos) {
  const std::string key = normaliseLemma(lemma);
  std::lock_guard<std::mutex> lock(libraryMutex());
  ensureOpenLocked();
  return static_cast<int>(sensesLocked(key, static_cast<int>(pos)).size());
}

std::vector<std::string> synonyms(std::string_view lemma, PartOfSpeech pos) {
  const std::string key = normaliseLemma(lemma);
  std::lock_guard<std::mutex> lock(libraryMutex());
  ensureOpenLocked();
  std::vector<std::string> out;
  for (long offset : sensesLocked(key, static_cast<int>(pos)))
    appendSynsetWordsLocked(static_cast<int>(pos), offset, key, out);
  return out;
}

std::vector<std::string> hypernymLemmas(std::string_view lemma, PartOfSpeech pos) {
  const std::string key = normaliseLemma(lemma);
  std::lock_guard<std::mutex> lock(libraryMutex());
  ensureOpenLocked();
  const int p = static_cast<int>(pos);
  // Satellite adjectives point at their cluster head with SIMPTR; that head plays the role of the
  // more general word. Nouns and verbs use hypernym (and instance-hypernym) pointers.
  std::vector<std::pair<int, long>> targets;
  for (long offset : sensesLocked(key, p)) {
    SynsetPtr s = read_synset(p, offset, nullptr);
    if (!s) continue;
    for (int i = 0; i < s->ptrcount; ++i) {
      const int type = s->ptrtyp[i];
      const bool up = pos == PartOfSpeech::kAdjective ? type == SIMPTR && s->sstype == SATELLITE
                                                      : type == HYPERPTR || type == INSTANCE;
      if (up && s->ppos[i] == p) targets.emplace_back(p, s->ptroff[i]);
    }
    free_synset(s);
  }
  std::vector<std::string> out;
  for (const auto& [tp, offset] : targets) appendSynsetWordsLocked(tp, offset, key, out);
  return out;
}

std::string dictionaryDir() {
  std::lock_guard<std::mutex> lock(libraryMutex());
  return searchDirLocked();
}

bool isOpen() {
  std::lock_guard<std::mutex> lock(libraryMutex());
  return g_open;
}

}  // namespace xmogen::wordnet
