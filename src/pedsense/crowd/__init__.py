"""pedsense.crowd"""
