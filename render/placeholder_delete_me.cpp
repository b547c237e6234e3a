// placeholder: delete once render/ has real sources
