method: improved
