#include "models/tokenizer.h"

#include <algorithm>
#include <mutex>
#include <stdexcept>
#include <unordered_map>

#include "core/wordnet_lookup.h"

namespace xmogen {

namespace {

namespace wn = wordnet;

// Returns the byte offset of the first invalid sequence, or npos.
size_t firstInvalidUtf8(const std::string& s) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const size_t n = s.size();
  size_t i = 0;
  while (i < n) {
    const unsigned char c = p[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    int len = 0;
    uint32_t cp = 0;
    if ((c & 0xE0) == 0xC0) {
      len = 2, cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3, cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4, cp = c & 0x07;
    } else {
      return i;  // a continuation byte or 0xF8..0xFF where a sequence should start
    }
    if (i + len > n) return i;
    for (int k = 1; k < len; ++k) {
      if ((p[i + k] & 0xC0) != 0x80) return i;
      cp = (cp << 6) | (p[i + k] & 0x3F);
    }
    // Overlong forms would let one character have several spellings; surrogates and code points
    // past U+10FFFF are not characters.
    static const uint32_t kMinForLength[5] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < kMinForLength[len] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return i;
    i += len;
  }
  return std::string::npos;
}

bool isWordByte(unsigned char c) { return c >= 0x80 || std::isalnum(c); }

// Words that WordNet's morphology would mangle: "as" -> "a" (the noun "As", arsenic), "its" ->
// "it", "this" -> "thi". They are function words; their surface form is their lemma.
bool isFunctionWord(const std::string& w) {
  static const char* const kWords[] = {"as", "its", "his",  "hers", "this",
                                       "us", "yes", "thus", "less"};
  for (const char* k : kWords)
    if (w == k) return true;
  return false;
}

// True when `base` comes from `word` by stripping or changing a suffix ("running" -> "run",
// "flies" -> "fly", "moving" -> "move"), false for WordNet's irregular exception forms ("left"
// -> "leave", "ground" -> "grind").
bool isSuffixInflection(const std::string& word, const std::string& base) {
  // "lying" -> "lie", "tying" -> "tie": the one suffix rule that changes two letters.
  if (word.size() > 4 && word.compare(word.size() - 4, 4, "ying") == 0 &&
      base == word.substr(0, word.size() - 4) + "ie")
    return true;
  size_t p = 0;
  while (p < word.size() && p < base.size() && word[p] == base[p]) ++p;
  return p >= 1 && p + 1 >= base.size();
}

std::string lemmatiseUncached(const std::string& word) {
  // Only plain lower-case words go to WordNet; numbers, punctuation and non-ASCII words are
  // their own lemma.
  if (word.size() < 2 || isFunctionWord(word)) return word;
  for (unsigned char c : word)
    if (!(std::islower(c) || c == '-' || c == '\'')) return word;
  // A word that is itself in WordNet ("left", "ground", "running") keeps its own spelling unless
  // the base form is a plain suffix inflection of it: "running" -> "run" is wanted, but "left"
  // must not become "leave" nor "ground" "grind" (exception-list readings of words that are far
  // more often the direction or the floor in a motion caption).
  const bool known = !wn::partsOfSpeech(word).empty();
  // Verbs first: captions describe actions, so "walks" and "leaves" read as verbs.
  for (wn::PartOfSpeech pos : {wn::PartOfSpeech::kVerb, wn::PartOfSpeech::kNoun,
                               wn::PartOfSpeech::kAdjective, wn::PartOfSpeech::kAdverb}) {
    // Several rules can apply ("swinging" -> "swinge" or "swing"): take the base form with the
    // most senses, the common word rather than the rare one.
    std::string best;
    int best_senses = 0;
    std::vector<std::string> bases = wn::baseForms(word, pos);
    // morphstr stops at its first matching rule, so "swinging" only yields "swinge"; the plain
    // "-ing"/"-ed" strip is offered as well and the sense count decides.
    if (pos == wn::PartOfSpeech::kVerb)
      for (const char* suffix : {"ing", "ed"}) {
        const size_t n = std::char_traits<char>::length(suffix);
        if (word.size() > n + 1 && word.compare(word.size() - n, n, suffix) == 0)
          bases.push_back(word.substr(0, word.size() - n));
      }
    for (const std::string& base : bases) {
      if (base.find('_') != std::string::npos) continue;
      if (known && !isSuffixInflection(word, base)) continue;
      const int senses = wn::senseCount(base, pos);
      if (senses == 0) continue;  // a stripped form that is not a word
      if (best.empty() || senses > best_senses) best = base, best_senses = senses;
    }
    if (!best.empty()) return best;
  }
  return word;
}

}  // namespace

std::vector<std::string> splitCaptionWords(const std::string& caption) {
  if (caption.size() > kMaxCaptionBytes)
    throw std::invalid_argument("caption is " + std::to_string(caption.size()) +
                                " bytes long; expected at most " +
                                std::to_string(kMaxCaptionBytes));
  if (const size_t bad = firstInvalidUtf8(caption); bad != std::string::npos)
    throw std::invalid_argument("caption is not valid UTF-8 (bad byte sequence at byte " +
                                std::to_string(bad) + ")");
  std::vector<std::string> words;
  std::string current;
  auto flush = [&] {
    if (current.empty()) return;
    // Possessive "'s" is its own token, so "dog's" counts as "dog".
    if (current.size() > 2 && current.compare(current.size() - 2, 2, "'s") == 0) {
      words.push_back(current.substr(0, current.size() - 2));
      words.emplace_back("'s");
    } else {
      words.push_back(current);
    }
    current.clear();
  };
  const size_t n = caption.size();
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(caption[i]);
    // U+00A0 (no-break space, C2 A0) is pasted from web pages often enough to count as a space.
    if (c == 0xC2 && i + 1 < n && static_cast<unsigned char>(caption[i + 1]) == 0xA0) {
      flush();
      ++i;
      continue;
    }
    if (isWordByte(c)) {
      current += static_cast<char>(std::tolower(c));
      continue;
    }
    if (c <= 0x20 || c == 0x7F) {  // whitespace and control characters separate words
      flush();
      continue;
    }
    // Apostrophes and hyphens inside a word belong to it ("don't", "four-legged").
    if ((c == '\'' || c == '-') && !current.empty() && i + 1 < n &&
        isWordByte(static_cast<unsigned char>(caption[i + 1]))) {
      current += static_cast<char>(c);
      continue;
    }
    flush();
    words.emplace_back(1, static_cast<char>(c));
  }
  flush();
  if (words.empty()) throw std::invalid_argument("caption is empty or only whitespace");
  return words;
}

std::string lemmatiseWord(const std::string& word) {
  // Memoised: building a vocabulary lemmatises every word of every caption, and WordNet lookups
  // take a global lock and seek in the index files. The cache is bounded so that a long-running
  // studio fed arbitrary prompts cannot grow it without limit.
  static std::mutex mutex;
  static std::unordered_map<std::string, std::string> cache;
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (auto it = cache.find(word); it != cache.end()) return it->second;
  }
  std::string lemma = lemmatiseUncached(word);
  std::lock_guard<std::mutex> lock(mutex);
  if (cache.size() > 200000) cache.clear();
  cache.emplace(word, lemma);
  return lemma;
}

std::vector<std::string> captionLemmas(const std::string& caption) {
  std::vector<std::string> words = splitCaptionWords(caption);
  for (std::string& w : words) w = lemmatiseWord(w);
  return words;
}

struct Tokenizer::Cache {
  std::mutex mutex;
  std::unordered_map<std::string, WordResolution> resolved;
};

Tokenizer::Tokenizer(Vocabulary vocabulary, int max_words)
    : vocabulary_(std::move(vocabulary)), max_words_(max_words), cache_(std::make_shared<Cache>()) {
  if (max_words < 1)
    throw std::invalid_argument("tokenizer: max_words must be >= 1, got " +
                                std::to_string(max_words));
}

WordResolution Tokenizer::resolve(const std::string& surface_word) const {
  {
    std::lock_guard<std::mutex> lock(cache_->mutex);
    if (auto it = cache_->resolved.find(surface_word); it != cache_->resolved.end())
      return it->second;
  }
  WordResolution r;
  // Callers may pass a word that did not come through splitCaptionWords ("Strolls").
  std::string lower = surface_word;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  r.lemma = lemmatiseWord(lower);
  auto take = [&](const std::string& token, WordResolution::Kind kind) {
    if (auto id = vocabulary_.find(token)) {
      r.token = token;
      r.id = *id;
      r.kind = kind;
      return true;
    }
    return false;
  };
  bool found =
      take(r.lemma, WordResolution::Kind::kExact) || take(lower, WordResolution::Kind::kExact);
  const bool plain = std::all_of(r.lemma.begin(), r.lemma.end(),
                                 [](unsigned char c) { return std::islower(c) || c == '-'; });
  if (!found && plain && r.lemma.size() >= 2) {
    // Synonyms of every part of speech before any hypernym: a same-synset word says the same
    // thing, a hypernym only something more general ("stroll" -> "walk").
    const std::vector<wn::PartOfSpeech> parts = wn::partsOfSpeech(r.lemma);
    for (size_t i = 0; i < parts.size() && !found; ++i)
      for (const std::string& s : wn::synonyms(r.lemma, parts[i]))
        if ((found = take(s, WordResolution::Kind::kSynonym))) break;
    for (size_t i = 0; i < parts.size() && !found; ++i)
      for (const std::string& h : wn::hypernymLemmas(r.lemma, parts[i]))
        if ((found = take(h, WordResolution::Kind::kHypernym))) break;
  }
  if (!found) r.token = Vocabulary::kUnkToken;
  std::lock_guard<std::mutex> lock(cache_->mutex);
  if (cache_->resolved.size() > 200000) cache_->resolved.clear();
  cache_->resolved.emplace(surface_word, r);
  return r;
}

std::vector<int64_t> Tokenizer::encode(const std::string& caption) const {
  std::vector<std::string> words = splitCaptionWords(caption);
  if (words.size() > static_cast<size_t>(max_words_)) words.resize(max_words_);
  std::vector<int64_t> ids;
  ids.reserve(words.size());
  for (const std::string& w : words) ids.push_back(resolve(w).id);
  return ids;
}

TokenizedBatch Tokenizer::encodeBatch(const std::vector<std::string>& captions, int pad_to) const {
  if (captions.empty()) throw std::invalid_argument("tokenizer: expected at least one caption");
  std::vector<std::vector<int64_t>> rows;
  int64_t length = std::max(pad_to, 1);
  for (size_t b = 0; b < captions.size(); ++b) {
    try {
      rows.push_back(encode(captions[b]));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("caption " + std::to_string(b) + ": " + e.what());
    }
    length = std::max<int64_t>(length, static_cast<int64_t>(rows.back().size()));
  }
  const int64_t batch = static_cast<int64_t>(rows.size());
  TokenizedBatch out;
  out.ids = torch::full({batch, length}, Vocabulary::kPad, torch::kInt64);
  out.padding = torch::ones({batch, length}, torch::kBool);
  auto ids = out.ids.accessor<int64_t, 2>();
  auto pad = out.padding.accessor<bool, 2>();
  for (int64_t b = 0; b < batch; ++b)
    for (size_t i = 0; i < rows[b].size(); ++i) {
      ids[b][i] = rows[b][i];
      pad[b][i] = false;
    }
  return out;
}

}  // namespace xmogen
