// Placeholder until the window program lands (owned by the ui/app helper); delete when real files exist.
