# Sources of persuade::filter, one per line (merged by union across branches).
