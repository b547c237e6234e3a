// placeholder: replaced by the app helper
